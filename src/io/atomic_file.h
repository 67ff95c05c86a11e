// Output files that appear complete or not at all: written to "<path>.tmp", renamed on commit().
// A write failure (disk full, unwritable directory) throws RunError naming the file; an
// uncommitted file is removed when the object dies, so no half-written output is ever left.
#pragma once
#include <cstdio>
#include <string>

namespace drumsim {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  // Reopens the temporary of an interrupted run, cut back to `offset` bytes, for appending.
  // Throws InputError when it is missing or shorter than `offset`.
  static AtomicFile resume(std::string path, long offset);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* handle() { return file_; }
  void write(const std::string& text);
  void printf(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  // Flushes, checks for errors, closes and renames into place. Throws RunError on failure.
  void commit();
  const std::string& path() const { return path_; }
  // Flushes to disk and returns the number of bytes written so far (for checkpoints).
  long flush_offset();
  // Closes without renaming or deleting: the temporary stays for a resume.
  void keep_temporary();
  AtomicFile(AtomicFile&& o) noexcept : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)), file_(o.file_) {
    o.file_ = nullptr;
  }

 private:
  AtomicFile() = default;
  void check();
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
};

// Writes a whole file atomically.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace drumsim
