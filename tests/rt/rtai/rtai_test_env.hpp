// Test helper: every RTAI test binary gets its own registry namespace (so parallel runs never
// share objects) and removes it at exit. Include from exactly one source per test binary.
#pragma once

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <thread>

#include "rtai_lxrt.h"

namespace rtai_test {

class NamespaceEnv : public ::testing::Environment {
 public:
  void SetUp() override {
    const std::string ns = "reflex-rtai-test-" + std::to_string(::getpid());
    ::setenv("REFLEX_RTAI_NAMESPACE", ns.c_str(), 1);
    ASSERT_STREQ(reflex_rtai_namespace(), ns.c_str());
    pid_ = ::getpid();
  }
  void TearDown() override {
    if (::getpid() == pid_) reflex_rtai_unlink();
  }

 private:
  pid_t pid_ = 0;
};

inline ::testing::Environment* const g_env = ::testing::AddGlobalTestEnvironment(new NamespaceEnv);

/// True if a thread of this process may use SCHED_FIFO (tried on a scratch thread).
inline bool fifo_permitted() {
  bool ok = false;
  std::thread t([&] {
    sched_param sp{};
    sp.sched_priority = 10;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  t.join();
  return ok;
}

}  // namespace rtai_test
