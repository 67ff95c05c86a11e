#include "io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace drumsim {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp";
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw RunError("cannot write " + path_ + ": " + std::strerror(errno));
}

AtomicFile AtomicFile::resume(std::string path, long offset) {
  AtomicFile f;
  f.path_ = std::move(path);
  f.tmp_ = f.path_ + ".tmp";
  // A run killed in its final phase (its outputs renamed, summary.json not yet written) left
  // the whole file under its own name: the same bytes as the temporary had, and more, so a copy
  // of it is taken back (and cut to the checkpoint's length below). A copy, not the file: a
  // resume that fails later removes its temporary, and the finished file must survive that.
  // Resume refused this run before.
  std::error_code ec;
  namespace fs = std::filesystem;
  if (!fs::exists(f.tmp_, ec) && fs::is_regular_file(f.path_, ec) &&
      fs::file_size(f.path_, ec) >= static_cast<std::uintmax_t>(offset) &&
      !fs::copy_file(f.path_, f.tmp_, ec))
    fs::remove(f.tmp_, ec);  // (a disk too full for the copy: no partial temporary stays)
  if (fs::is_directory(f.tmp_, ec))
    throw InputError(f.tmp_ + ": a directory, not the interrupted run's partial output");
  f.file_ = std::fopen(f.tmp_.c_str(), "r+b");
  if (!f.file_) throw InputError(f.tmp_ + ": partial output of the interrupted run is missing");
  std::fseek(f.file_, 0, SEEK_END);
  if (std::ftell(f.file_) < offset || ftruncate(fileno(f.file_), offset) != 0 ||
      std::fseek(f.file_, offset, SEEK_SET) != 0) {
    std::fclose(f.file_);
    f.file_ = nullptr;
    throw InputError(f.tmp_ + ": shorter than the checkpoint says; cannot resume");
  }
  return f;
}

long AtomicFile::flush_offset() {
  if (std::fflush(file_) != 0 || fsync(fileno(file_)) != 0) check();
  return std::ftell(file_);
}

void AtomicFile::keep_temporary() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::check() {
  if (std::ferror(file_)) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    std::remove(tmp_.c_str());
    throw RunError("write failed for " + path_ + ": " + std::strerror(err ? err : EIO));
  }
}

void AtomicFile::write(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) check();
}

void AtomicFile::printf(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  const int r = std::vfprintf(file_, fmt, ap);
  va_end(ap);
  if (r < 0) check();
}

void AtomicFile::commit() {
  if (!file_) throw RunError("internal: " + path_ + " committed twice");
  const bool flushed = std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
  const int err = errno;
  if (!flushed || std::ferror(file_)) {
    std::fclose(file_);
    file_ = nullptr;
    std::remove(tmp_.c_str());
    throw RunError("write failed for " + path_ + ": " + std::strerror(err ? err : EIO));
  }
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp_.c_str());
    throw RunError("cannot rename " + tmp_ + " to " + path_ + ": " + std::strerror(e));
  }
}

void write_file_atomic(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

}  // namespace drumsim
