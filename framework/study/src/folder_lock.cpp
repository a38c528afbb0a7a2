#include "folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "ramppi/sim/text_files.hpp"

namespace ramppi::detail {

namespace fs = std::filesystem;

FolderLock::FolderLock(const fs::path& dir, bool try_only) : file_(dir / "study.lock") {
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError(file_, errno, "create the lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
      held_ = true;
      const std::string pid = fmt::format("{}\n", ::getpid());
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
        throw OutputError(file_, errno);
      return;
    }
    if (errno != EWOULDBLOCK) throw OutputError(file_, errno, "lock");
    if (try_only) return;
    throw std::runtime_error(fmt::format(
        "another study is running into {} ({}; lock file {}): wait for it to finish or stop it, "
        "or give this one another --out folder",
        dir.string(), holder(), file_.string()));
  }

std::string FolderLock::holder() const {
    for (int attempt = 0; attempt < 20; ++attempt) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      const long pid = n > 0 ? std::strtol(buf, nullptr, 10) : 0;
      if (pid > 0) return fmt::format("pid {}", pid);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return "pid unknown";
  }

}  // namespace ramppi::detail
