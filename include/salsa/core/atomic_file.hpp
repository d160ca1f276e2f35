// All-or-nothing file writes: a file is written to PATH.tmp and renamed to PATH
// only once every byte reached the disk, so a failed or interrupted write never
// leaves a torn PATH (an existing PATH stays as it was) and no PATH.tmp behind.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>

namespace salsa {

// One file being written through PATH.tmp. Not copyable; one writer per path.
class AtomicFile {
 public:
  // Creates (truncates) PATH.tmp for binary writing. Throws std::runtime_error
  // "cannot write 'PATH.tmp': REASON (does the folder exist?)".
  explicit AtomicFile(std::filesystem::path path);

  // Without a successful commit(): closes and removes PATH.tmp; PATH is not touched.
  ~AtomicFile();

  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The stream on PATH.tmp (valid until commit()).
  std::ostream& stream() { return out_; }

  // Flushes and closes PATH.tmp and renames it to PATH. Throws std::runtime_error
  // naming the path (and removes PATH.tmp) when writing or renaming failed,
  // std::logic_error when called twice.
  void commit();

  // The final path.
  const std::filesystem::path& path() const { return path_; }
  // The temporary path (PATH.tmp).
  const std::filesystem::path& tmp_path() const { return tmp_path_; }
  // True after a successful commit().
  bool committed() const { return committed_; }

 private:
  std::filesystem::path path_;      // final path
  std::filesystem::path tmp_path_;  // path_ + ".tmp"
  std::ofstream out_;               // open on tmp_path_ until commit()
  bool committed_ = false;          // true after a successful commit()
};

// Calls write(stream) on PATH.tmp, then renames it to PATH; on any failure
// (write throwing included) the temporary is removed, PATH is left untouched
// and the exception propagates (std::runtime_error naming the path for I/O errors).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

// Opens PATH for binary reading; throws std::runtime_error naming the path and the reason.
std::ifstream open_for_reading(const std::filesystem::path& path);

}  // namespace salsa
