#include "aerostack/util/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "aerostack/util/error.h"

namespace aerostack {

namespace fs = std::filesystem;

void CheckWritableOutputPath(const std::string& path) {
  if (path.empty()) throw Error("empty output path");
  fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw Error(path + ": is a directory, expected a file path");
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec)) {
    throw Error(path + ": output directory " + dir.string() + " does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw Error(path + ": output directory " + dir.string() + " is not writable");
  }
}

AtomicOutputFile::AtomicOutputFile(std::string path) : path_(std::move(path)) {
  CheckWritableOutputPath(path_);
  file_ = std::fopen(partial_path().c_str(), "wb");
  if (file_ == nullptr) {
    throw Error(path_ + ": cannot create output file: " + std::strerror(errno));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  if (!written_) {
    std::error_code ec;
    fs::remove(partial_path(), ec);  // best effort: a destructor does not throw
  }
}

void AtomicOutputFile::Write(std::string_view text) {
  AEROSTACK_CHECK(file_ != nullptr);
  written_ = written_ || !text.empty();
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw Error(path_ + ": write failed: " + std::strerror(errno));
  }
}

void AtomicOutputFile::Flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) {
    throw Error(path_ + ": write failed: " + std::strerror(errno));
  }
}

void AtomicOutputFile::Commit() {
  if (file_ == nullptr) return;
  Flush();
  ::fsync(::fileno(file_));
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  fs::rename(partial_path(), path_, ec);
  if (ec) throw Error(path_ + ": cannot rename from " + partial_path() + ": " + ec.message());
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  AtomicOutputFile file(path);
  file.Write(contents);
  file.Commit();
}

}  // namespace aerostack
