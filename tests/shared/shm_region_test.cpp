// ShmRegion: create/open/unlink, permissions (0660, never world-writable even with umask 0, group
// option), version/kind/size mismatch refusal naming both values, stale-region detection and
// reclaim when the creator pid is gone.
#include "shared/shm_region.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>

#include "test_util.hpp"

using namespace reflex;

namespace {

struct Unlink {
  std::string name;
  ~Unlink() { (void)shm::Region::unlink(name); }
};

struct stat stat_of(const std::string& name) {
  struct stat st {};
  EXPECT_EQ(::stat(("/dev/shm/" + name).c_str(), &st), 0) << name;
  return st;
}

// Restores the umask when a test returns, even early.
struct UmaskGuard {
  mode_t old;
  explicit UmaskGuard(mode_t m) : old(::umask(m)) {}
  ~UmaskGuard() { ::umask(old); }
};

}  // namespace

TEST(ShmRegion, CreateOpenUnlink) {
  Unlink u{test::shm_name("region")};
  (void)shm::Region::unlink(u.name);
  auto r = shm::Region::create(u.name, "reflex.test", 3, 1000);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->is_creator());
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(r->payload()) % 64, 0u);
  EXPECT_GE(r->payload_size(), 1000u);
  EXPECT_EQ(r->header().creator_pid, ::getpid());
  std::memcpy(r->payload(), "hello", 6);

  auto o = shm::Region::open(u.name, "reflex.test", 3, 1000);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_FALSE(o->is_creator());
  EXPECT_STREQ(static_cast<const char*>(o->payload()), "hello");  // same memory

  auto dup = shm::Region::create(u.name, "reflex.test", 3, 1000);
  ASSERT_FALSE(dup);
  EXPECT_EQ(dup.error().code, Errc::already_exists);
  EXPECT_NE(dup.error().message.find(std::to_string(::getpid())), std::string::npos) << dup.error().message;

  auto info = shm::Region::inspect(u.name);
  EXPECT_TRUE(info.exists);
  EXPECT_FALSE(info.stale);
  EXPECT_EQ(info.kind, "reflex.test");
  EXPECT_EQ(info.layout_version, 3u);

  ASSERT_TRUE(shm::Region::unlink(u.name));
  EXPECT_TRUE(shm::Region::unlink(u.name));  // not_found is fine
  auto gone = shm::Region::open(u.name, "reflex.test", 3, 1000);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().code, Errc::not_found);
  EXPECT_STREQ(static_cast<const char*>(o->payload()), "hello");  // mappings outlive the name
  EXPECT_FALSE(shm::Region::create("a/b", "reflex.test", 1, 8));
  EXPECT_FALSE(shm::Region::create("", "reflex.test", 1, 8));
}

TEST(ShmRegion, Mode0660NeverWorldWritableEvenWithUmask0) {
  UmaskGuard um(0);
  Unlink u{test::shm_name("perm")};
  (void)shm::Region::unlink(u.name);
  shm::CreateOptions o;
  o.mode = 0666;  // asks for world access: must be refused silently
  auto r = shm::Region::create(u.name, "reflex.test", 1, 64, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(stat_of(u.name).st_mode & 07777, 0660u);
  ASSERT_TRUE(shm::Region::unlink(u.name));

  // Default options under a restrictive umask still give the group its bits.
  ::umask(077);
  auto d = shm::Region::create(u.name, "reflex.test", 1, 64);
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(stat_of(u.name).st_mode & 07777, 0660u);
}

TEST(ShmRegion, GroupOption) {
  if (::geteuid() != 0) GTEST_SKIP() << "chgrp to an arbitrary group needs root";
  Unlink u{test::shm_name("group")};
  (void)shm::Region::unlink(u.name);
  shm::CreateOptions o;
  o.group = 4242;
  auto r = shm::Region::create(u.name, "reflex.test", 1, 64, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(stat_of(u.name).st_gid, 4242u);
  EXPECT_EQ(stat_of(u.name).st_mode & 07777, 0660u);
}

TEST(ShmRegion, RefusesOtherVersionKindOrSizeNamingBoth) {
  Unlink u{test::shm_name("mismatch")};
  (void)shm::Region::unlink(u.name);
  auto r = shm::Region::create(u.name, "reflex.test", 3, 1000);
  ASSERT_TRUE(r) << r.error().message;

  auto v = shm::Region::open(u.name, "reflex.test", 4, 1000);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code, Errc::version_mismatch);
  EXPECT_NE(v.error().message.find("layout version 3"), std::string::npos) << v.error().message;
  EXPECT_NE(v.error().message.find("expects version 4"), std::string::npos) << v.error().message;

  auto k = shm::Region::open(u.name, "reflex.other", 3, 1000);
  ASSERT_FALSE(k);
  EXPECT_EQ(k.error().code, Errc::version_mismatch);
  EXPECT_NE(k.error().message.find("'reflex.test'"), std::string::npos) << k.error().message;
  EXPECT_NE(k.error().message.find("'reflex.other'"), std::string::npos) << k.error().message;

  auto s = shm::Region::open(u.name, "reflex.test", 3, 5000);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::size_mismatch);
  EXPECT_NE(s.error().message.find("1024"), std::string::npos) << s.error().message;  // 1000 rounded to 64
  EXPECT_NE(s.error().message.find("5056"), std::string::npos) << s.error().message;
}

TEST(ShmRegion, StaleRegionOfDeadCreatorIsDetectedAndReclaimed) {
  Unlink u{test::shm_name("stale")};
  (void)shm::Region::unlink(u.name);
  // A child creates the region and dies without cleaning up (like a crashed run).
  const pid_t child = test::fork_child([&] {
    auto r = shm::Region::create(u.name, "reflex.test", 1, 128);
    return r ? 0 : 1;
  });
  ASSERT_EQ(test::wait_child(child), 0);

  auto info = shm::Region::inspect(u.name);
  ASSERT_TRUE(info.exists);
  EXPECT_TRUE(info.stale);
  EXPECT_EQ(info.creator_pid, child);

  shm::CreateOptions keep;
  keep.reclaim_stale = false;
  auto refused = shm::Region::create(u.name, "reflex.test", 1, 128, keep);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::stale);
  EXPECT_NE(refused.error().message.find(std::to_string(child)), std::string::npos) << refused.error().message;

  auto reclaimed = shm::Region::create(u.name, "reflex.test", 1, 128);  // reclaim_stale = true
  ASSERT_TRUE(reclaimed) << reclaimed.error().message;
  EXPECT_EQ(reclaimed->header().creator_pid, ::getpid());
  EXPECT_FALSE(shm::Region::inspect(u.name).stale);
}

TEST(ShmRegion, ProcessAliveTracksPidAndStarttime) {
  EXPECT_TRUE(shm::process_alive(::getpid()));
  const auto start = shm::process_starttime(::getpid());
  EXPECT_NE(start, 0u);
  EXPECT_TRUE(shm::process_alive(::getpid(), start));
  EXPECT_FALSE(shm::process_alive(::getpid(), start + 1));  // "pid reused"
  EXPECT_FALSE(shm::process_alive(0));
  const pid_t child = test::fork_child([] { return 0; });
  ASSERT_EQ(test::wait_child(child), 0);
  EXPECT_FALSE(shm::process_alive(child));
}
