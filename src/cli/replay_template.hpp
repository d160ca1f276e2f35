// The HTML/CSS/JS template of the replay page, compiled into the binary (an
// installed `salsa` needs no source tree). It loads nothing from the network.
// @@SALSA_TITLE@@ (twice) and @@SALSA_DATA@@ (once) mark where the title and
// the data object go.
#pragma once

#include <string>

namespace salsa::cli {

// The template text.
std::string replay_template();

}  // namespace salsa::cli
