// Numbers as people read them in messages: the one formatter of byte counts
// (memory estimates of the CLI, feasibility messages of the trainers).
#pragma once

#include <string>

namespace salsa {

// Decimal units: "3 MB", "2.5 GB", "304 GB", "1.2 TB", "1e+06 TB" (one decimal
// below 10 of a unit from GB up, none in MB; 3 digits from 1000 TB).
std::string format_bytes(double bytes);

}  // namespace salsa
