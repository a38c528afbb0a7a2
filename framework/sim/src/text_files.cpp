#include "ramppi/sim/text_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace ramppi {

std::string json_floats(const std::vector<float>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += fmt::format("{}{:.5g}", i ? ", " : "", v[i]);
  return o + "]";
}

std::string json_escape(const std::string& v) {
  std::string o;
  for (char c : v) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      o += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    o += c;
  }
  return o;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string output_error_advice(int err) {
  switch (err) {
    case ENOSPC: return "the disk is full: free some space or write to another folder";
    case EDQUOT: return "the disk quota is used up: free some space or write to another folder";
    case EFBIG: return "the file is larger than this file system allows";
    case EACCES:
    case EPERM: return "no permission to write there: choose a folder you can write";
    case EROFS: return "the file system is read-only: choose another folder";
    case ENOENT: return "the folder does not exist";
    case ENOTDIR: return "a part of the path is a file, not a folder";
    case EISDIR: return "that name is a folder";
    case ENAMETOOLONG: return "the path is too long: choose a shorter folder";
    case EIO: return "the device reported an I/O error";
    default: return "check the folder and the free space";
  }
}

OutputError::OutputError(const fs::path& file, int err, const std::string& doing)
    : std::runtime_error(fmt::format("cannot {} {}: {}: {}", doing, file.string(),
                                     std::strerror(err), output_error_advice(err))),
      file_(file),
      err_(err) {}

OutputFile::OutputFile(fs::path file, bool durable)
    : file_(std::move(file)), tmp_(file_.string() + ".tmp"), durable_(durable) {
  struct stat st {};
  if (::stat(file_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw OutputError(file_, EISDIR);
  if (::stat(file_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A device or pipe (/dev/stdout, a FIFO): written in place, never replaced by a rename.
    fd_ = ::open(file_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw OutputError(file_, errno);
    tmp_.clear();
    return;
  }
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(file_, errno);
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
  }
}

void OutputFile::write(std::string_view text) {
  buf_.append(text);
  if (buf_.size() >= (1u << 13)) flush();  // like a filebuf: a killed run loses little
}

void OutputFile::flush() {
  size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw OutputError(file_, errno);
    done += static_cast<size_t>(n);
  }
  buf_.clear();
}

void OutputFile::commit() {
  flush();
  if (durable_ && !tmp_.empty() && ::fsync(fd_) != 0) throw OutputError(file_, errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {  // NFS and some FUSE file systems report write errors here
    const int err = errno;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    throw OutputError(file_, err);
  }
  if (tmp_.empty()) return;
  if (::rename(tmp_.c_str(), file_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    throw OutputError(file_, err, "replace");
  }
}

void create_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir, ec.value(), "create the folder");
}

void write_text(const fs::path& p, const std::string& text, bool durable) {
  OutputFile out(p, durable);
  out.write(text);
  out.commit();
}

}  // namespace ramppi
