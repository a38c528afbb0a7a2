// One study per folder: an exclusive flock on <out>/study.lock (folder_lock.cpp).
#pragma once
#include <filesystem>
#include <string>

#include <unistd.h>

namespace ramppi::detail {

// One study per folder: an exclusive flock on <out>/study.lock, held while the study runs and
// released by the kernel when the process ends (a kill -9 included). The file holds the
// holder's pid, for the message of a study that is refused.
class FolderLock {
 public:
  // Throws std::runtime_error when another process holds the lock (unless `try_only`: then
  // held() says whether this process got it).
  FolderLock(const std::filesystem::path& dir, bool try_only);
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  bool held() const { return held_; }
  // "pid N" of the holder, as written in the lock file (it writes it right after locking).
  std::string holder() const;

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  bool held_ = false;
};


}  // namespace ramppi::detail
