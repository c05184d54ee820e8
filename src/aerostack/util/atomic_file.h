// Output files that are written incrementally and appear atomically.
//
// Data goes to "<path>.partial" and is flushed after every Flush() (the CLI
// flushes after every finished frame), so an interrupted or crashed run keeps
// every finished frame in the partial file. Commit() renames it to <path>;
// a run stopped by SIGINT/SIGTERM commits what it has. A file destroyed
// before anything was written to it (a run that failed while setting up)
// leaves nothing behind: there is nothing to keep.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace aerostack {

class AtomicOutputFile {
 public:
  // Throws aerostack::Error if the file cannot be created (checked before any
  // processing starts, so a bad output path fails at once).
  explicit AtomicOutputFile(std::string path);
  // Leaves the .partial file if not committed and written to; removes it if
  // nothing was written.
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  void Write(std::string_view text);
  void Flush();
  // Flushes, fsyncs, closes and renames to the final path.
  void Commit();

  const std::string& path() const { return path_; }
  std::string partial_path() const { return path_ + ".partial"; }
  bool committed() const { return file_ == nullptr && committed_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  bool written_ = false;  // any Write() with data
};

// Writes a whole file atomically (temp + rename). Throws aerostack::Error.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// Throws aerostack::Error unless the directory that will hold `path` exists
// and is writable.
void CheckWritableOutputPath(const std::string& path);

}  // namespace aerostack
