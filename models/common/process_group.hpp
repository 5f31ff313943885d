// posix_spawn attributes that start a program in a process group of its own, so that a timeout
// can kill the group (kill(-pid, SIGKILL)) and with it whatever the program started (a wrapper
// script's children would otherwise be left running, their parent init).
#pragma once

#include <spawn.h>

namespace div2a {

class OwnProcessGroup {
 public:
  OwnProcessGroup() {
    posix_spawnattr_init(&attr_);
    posix_spawnattr_setflags(&attr_, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr_, 0);
  }
  ~OwnProcessGroup() { posix_spawnattr_destroy(&attr_); }
  OwnProcessGroup(const OwnProcessGroup&) = delete;
  OwnProcessGroup& operator=(const OwnProcessGroup&) = delete;
  const posix_spawnattr_t* get() const { return &attr_; }

 private:
  posix_spawnattr_t attr_;
};

}  // namespace div2a
