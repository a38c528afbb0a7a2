// Output files of runs and studies: JSON fragments, and the one writer of every output file.
//
// Every output (summary.json, log.csv, world.json, results.csv, row.csv, aggregate.csv,
// study.json, bench --json and --samples-csv) is written by OutputFile: into <file>.tmp beside
// it, every write(2) checked, then flushed, fsync'ed and renamed over <file>. A reader sees
// the old file or the whole new one; a failed write (a full disk, a read-only folder) throws
// OutputError naming the file and the system's reason, and leaves no partial file under the
// real name, so a folder left by a failed run or study resumes cleanly.
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ramppi {

// "[1.5, 2, ...]", each value with 5 significant digits.
std::string json_floats(const std::vector<float>& v);
// The body of a JSON string: quotes, backslashes and control characters escaped.
std::string json_escape(const std::string& v);

// The whole file; empty when it cannot be read.
std::string read_text(const std::filesystem::path& p);

// A file that could not be written: "cannot write <file>: <strerror>: <what to do>".
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::filesystem::path& file, int err, const std::string& doing = "write");
  const std::filesystem::path& file() const { return file_; }
  int error_code() const { return err_; }

 private:
  std::filesystem::path file_;
  int err_;
};

// What to do about errno `err` when writing files, e.g. ENOSPC: "the disk is full: free space
// or write elsewhere".
std::string output_error_advice(int err);

// A file written whole or not at all (see the top of this header).
class OutputFile {
 public:
  // Opens <file>.tmp (truncated). `durable`: fsync before the rename (results; temp files of
  // a dry run need not). Throws OutputError.
  explicit OutputFile(std::filesystem::path file, bool durable = true);
  ~OutputFile();  // removes the temp file when commit() was not reached
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view text);  // buffered; throws OutputError
  // Flushes, fsyncs (when durable), closes and renames the temp file over the file.
  void commit();
  const std::filesystem::path& path() const { return file_; }

 private:
  void flush();
  std::filesystem::path file_, tmp_;
  std::string buf_;
  int fd_ = -1;
  bool durable_;
};

// create_directories, with an OutputError ("cannot create the folder <dir>: ...") on failure.
void create_folder(const std::filesystem::path& dir);

// Writes `text` to p through an OutputFile. Throws OutputError naming the file.
void write_text(const std::filesystem::path& p, const std::string& text, bool durable = true);

}  // namespace ramppi
