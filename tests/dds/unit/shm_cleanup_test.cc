// RemoveStaleShmFiles: the Fast DDS shared-memory files of a process killed with kill -9 are
// removed, those of live processes and every unrelated file are kept. Once with files laid out and
// locked exactly as Fast DDS 2.9 does (flock on the `_el` / `_sl` lock files) in a temporary
// directory, once with a real Fast DDS participant in /dev/shm.

#include "skein/dds/shm_cleanup.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

extern char** environ;

namespace skein::dds {
namespace {

namespace fs = std::filesystem;

constexpr const char* kChildEnv = "SKEIN_SHM_CLEANUP_CHILD_READY";
constexpr std::chrono::milliseconds kNoMinAge{0};  // the files here are all just created

bool WaitFor(const std::function<bool()>& ready, std::chrono::seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!ready()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void Touch(const fs::path& p) { std::ofstream(p) << "x"; }

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

class ShmCleanupTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skein_shm_cleanup_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    for (pid_t pid : children_) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    fs::remove_all(dir_);
  }

  // Forks a process that holds flock(`op`) on each of `locks` (created in dir_, as Fast DDS's
  // RobustExclusiveLock / RobustSharedLock do) until killed. Only system calls after fork.
  pid_t HoldLocks(const std::vector<std::string>& locks, int op) {
    int pipe_fds[2];
    EXPECT_EQ(::pipe(pipe_fds), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      for (const std::string& name : locks) {
        const int fd = ::open((dir_ / name).c_str(), O_CREAT | O_RDONLY, 0666);
        if (fd < 0 || ::flock(fd, op | LOCK_NB) != 0) ::_exit(2);
      }
      const char ok = 1;
      if (::write(pipe_fds[1], &ok, 1) != 1) ::_exit(3);
      for (;;) ::pause();
    }
    ::close(pipe_fds[1]);
    char ok = 0;
    EXPECT_EQ(::read(pipe_fds[0], &ok, 1), 1) << "the lock holder failed";
    ::close(pipe_fds[0]);
    children_.push_back(pid);
    return pid;
  }

  static void Kill9(pid_t pid) {
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status));
  }

  fs::path dir_;
  std::vector<pid_t> children_;
};

TEST_F(ShmCleanupTest, RemovesOnlyTheFilesOfKilledOwners) {
  // A killed participant: its segment and lock, an exclusive port and a shared port it listened
  // on (with their named mutexes).
  const std::vector<std::string> dead_segment = {"fastrtps_0123456789abcdef0123456789abcdef",
                                                 "fastrtps_0123456789abcdef0123456789abcdef_el"};
  const std::vector<std::string> dead_port = {"fastrtps_port7411", "sem.fastrtps_port7411_mutex",
                                              "fastrtps_port7411_el"};
  const std::vector<std::string> dead_shared_port = {
      "fastrtps_port7400", "sem.fastrtps_port7400_mutex", "fastrtps_port7400_sl"};
  // A live participant, with an exclusive and a shared lock.
  const std::vector<std::string> live = {"fastrtps_fedcba9876543210",
                                         "fastrtps_fedcba9876543210_el", "fastrtps_port7413",
                                         "sem.fastrtps_port7413_mutex", "fastrtps_port7413_el"};
  const std::vector<std::string> live_shared = {"fastrtps_port7412", "fastrtps_port7412_sl"};
  // Unrelated, or without a lock file (a port whose listener closed cleanly): never touched.
  const std::vector<std::string> others = {"fastrtps_port7415", "sem.fastrtps_port7415_mutex",
                                           "other_el",          "fastrtps_not-hex_el",
                                           "fastrtps_portx_el", "fast_datasharing_01.0f_el"};
  for (const auto* group :
       {&dead_segment, &dead_port, &dead_shared_port, &live, &live_shared, &others}) {
    for (const std::string& f : *group) Touch(dir_ / f);
  }
  const pid_t dead = HoldLocks({dead_segment[1], dead_port[2]}, LOCK_EX);
  const pid_t dead_shared = HoldLocks({dead_shared_port[2]}, LOCK_SH);
  HoldLocks({live[1], live[4]}, LOCK_EX);
  HoldLocks({live_shared[1]}, LOCK_SH);
  HoldLocks({live_shared[1]}, LOCK_SH);  // two shared listeners

  // While everyone is alive nothing is stale.
  const std::set<std::string> all = Names(dir_);
  ShmCleanupReport r = RemoveStaleShmFiles(dir_, kNoMinAge);
  EXPECT_TRUE(r.removed.empty());
  EXPECT_EQ(Names(dir_), all);
  EXPECT_EQ(r.live.size(), 6u);

  Kill9(dead);
  Kill9(dead_shared);
  r = RemoveStaleShmFiles(dir_, kNoMinAge);
  std::set<std::string> expected_removed;
  for (const auto* group : {&dead_segment, &dead_port, &dead_shared_port}) {
    expected_removed.insert(group->begin(), group->end());
  }
  EXPECT_EQ(std::set<std::string>(r.removed.begin(), r.removed.end()), expected_removed);
  EXPECT_TRUE(r.failed.empty());
  std::set<std::string> expected_left;
  for (const auto* group : {&live, &live_shared, &others}) {
    expected_left.insert(group->begin(), group->end());
  }
  EXPECT_EQ(Names(dir_), expected_left);
  EXPECT_TRUE(RemoveStaleShmFiles(dir_, kNoMinAge).removed.empty());  // idempotent
}

// A lock file just created may not be flocked yet by its (starting) owner: kept by default.
TEST_F(ShmCleanupTest, KeepsAFreshUnlockedGroupUntilItIsOldEnough) {
  Touch(dir_ / "fastrtps_port7420");
  Touch(dir_ / "fastrtps_port7420_el");
  EXPECT_TRUE(RemoveStaleShmFiles(dir_).removed.empty());
  EXPECT_TRUE(fs::exists(dir_ / "fastrtps_port7420"));
  fs::last_write_time(dir_ / "fastrtps_port7420_el",
                      fs::file_time_type::clock::now() - std::chrono::seconds(10));
  EXPECT_EQ(RemoveStaleShmFiles(dir_).removed.size(), 2u);
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port7420"));
}

TEST_F(ShmCleanupTest, KeepsAStaleGroupThatALiveProcessStillMaps) {
  // A dead listener's port (its lock free) that this process, like a live sender, still maps.
  Touch(dir_ / "fastrtps_port7421");
  Touch(dir_ / "fastrtps_port7421_el");
  const int fd = ::open((dir_ / "fastrtps_port7421").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  void* map = ::mmap(nullptr, 1, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  ASSERT_NE(map, MAP_FAILED);
  ShmCleanupReport r = RemoveStaleShmFiles(dir_, kNoMinAge);
  EXPECT_TRUE(r.removed.empty());
  EXPECT_EQ(r.mapped, std::vector<std::string>{"fastrtps_port7421"});
  EXPECT_TRUE(fs::exists(dir_ / "fastrtps_port7421_el"));
  ::munmap(map, 1);
  r = RemoveStaleShmFiles(dir_, kNoMinAge);
  EXPECT_EQ(r.removed.size(), 2u) << "no longer mapped: stale";
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port7421"));
}

TEST_F(ShmCleanupTest, TheReservedParticipantIdSkipsPortsWithALockFile) {
  // Domain 5: participant k listens on 8660 + 2k (metatraffic) and 8661 + 2k (user).
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 0);
  Touch(dir_ / "fastrtps_port8660_el");  // k = 0: a listener's (live or dead) metatraffic port
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 1);
  Touch(dir_ / "fastrtps_port8663_sl");  // k = 1: its user port
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 2);
  Touch(dir_ / "fastrtps_port8664");  // k = 2: a port closed cleanly, no lock: reusable
  Touch(dir_ / "fastrtps_port8665");
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 2);
  EXPECT_EQ(ReserveShmParticipantId(dir_, 6).id(), 0) << "another domain's ports";
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5, {}, 1).id(), -1) << "none free up to max_id";
}

TEST_F(ShmCleanupTest, AHostCanHoldMoreThan120Participants) {
  // 128 agents, netem and the ground station: ids 0..119 taken (domain 5: 8660 + 2k), the next
  // one is 120, whose ports (8900, 8901) lie in domain 6's range.
  for (int k = 0; k < 120; ++k)
    Touch(dir_ / ("fastrtps_port" + std::to_string(8660 + 2 * k) + "_el"));
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 120);
  for (int k = 120; k <= kMaxShmParticipantId; ++k) {
    Touch(dir_ / ("fastrtps_port" + std::to_string(8660 + 2 * k) + "_el"));
  }
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), -1);
}

TEST_F(ShmCleanupTest, AReservedParticipantIdIsNotGivenTwiceUntilReleased) {
  ShmParticipantIdReservation first = ReserveShmParticipantId(dir_, 5);
  EXPECT_EQ(first.id(), 0);
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port8660_el")) << "Fast DDS has made no port files yet";
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 1) << "0 is reserved, though no port says so";
  Touch(dir_ / "fastrtps_port8662_el");  // k = 1 taken by a Fast DDS listener
  {
    const ShmParticipantIdReservation second = ReserveShmParticipantId(dir_, 5);
    EXPECT_EQ(second.id(), 2) << "0 is reserved, 1 has a listener";
    // Another process starting now sees 0 and 2 reserved too (flock is between processes).
    const pid_t child = fork();
    if (child == 0) _exit(ReserveShmParticipantId(dir_, 5).id());
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
  }
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 2) << "released with its reservation";
  EXPECT_EQ(ReserveShmParticipantId(dir_, 6).id(), 0) << "another domain's ids";
  ShmParticipantIdReservation moved = std::move(first);
  EXPECT_EQ(moved.id(), 0);
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5, {}, 1).id(), -1) << "none free up to max_id";
  moved = ShmParticipantIdReservation();
  EXPECT_EQ(ReserveShmParticipantId(dir_, 5).id(), 0) << "released by assignment";
  EXPECT_EQ(ReserveShmParticipantId(dir_ / "nope", 5).id(), -1) << "no directory for the locks";
}

TEST_F(ShmCleanupTest, AMissingDirectoryGivesAnEmptyReport) {
  const ShmCleanupReport r = RemoveStaleShmFiles(dir_ / "nope", kNoMinAge);
  EXPECT_TRUE(r.removed.empty());
  EXPECT_TRUE(r.live.empty());
}

// The lock files a process holds open, from /proc/<pid>/fd: Fast DDS keeps each `_el` / `_sl`
// open (and flocked) for as long as the segment or port is in use.
std::vector<std::string> OpenShmLockFiles(pid_t pid) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code link_ec;
    const fs::path target = fs::read_symlink(e.path(), link_ec);
    if (link_ec || target.parent_path() != kDefaultShmDir) continue;
    const std::string name = target.filename().string();
    if (name.rfind("fastrtps_", 0) == 0 &&
        (name.size() > 3 &&
         (name.substr(name.size() - 3) == "_el" || name.substr(name.size() - 3) == "_sl"))) {
      out.push_back(name);
    }
  }
  return out;
}

TEST_F(ShmCleanupTest, RemovesWhatAKilledFastDdsParticipantLeftInDevShm) {
  if (!fs::is_directory(kDefaultShmDir)) GTEST_SKIP() << "no /dev/shm";
  const fs::path ready = dir_ / "ready";
  // A fresh process (this binary, running only the child test below) so that Fast DDS starts
  // there from scratch; posix_spawn, not fork, because Fast DDS threads may exist here.
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const std::string filter = "--gtest_filter=ShmCleanupChild.HoldAParticipantUntilKilled";
  const std::string env_ready = std::string(kChildEnv) + "=" + ready.string();
  std::vector<char*> argv = {const_cast<char*>(self.c_str()), const_cast<char*>(filter.c_str()),
                             nullptr};
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  envp.push_back(const_cast<char*>(env_ready.c_str()));
  envp.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), envp.data()), 0);
  children_.push_back(pid);
  ASSERT_TRUE(WaitFor([&] { return fs::exists(ready); }, std::chrono::seconds(30)))
      << "the Fast DDS child did not start";
  const std::vector<std::string> locks = OpenShmLockFiles(pid);
  ASSERT_FALSE(locks.empty()) << "the child holds no Fast DDS lock file in /dev/shm";
  bool has_segment = false;
  for (const std::string& l : locks) {
    const std::string base = l.substr(0, l.size() - 3);
    has_segment = has_segment || (base.find("_port") == std::string::npos &&
                                  fs::exists(fs::path(kDefaultShmDir) / base));
  }
  EXPECT_TRUE(has_segment) << "no participant segment next to its _el lock";

  // Alive: none of its files is touched.
  ShmCleanupReport r = RemoveStaleShmFiles(kDefaultShmDir, kNoMinAge);
  for (const std::string& l : locks) {
    EXPECT_TRUE(fs::exists(fs::path(kDefaultShmDir) / l)) << l << " removed while alive";
  }

  Kill9(pid);
  children_.clear();
  for (const std::string& l : locks) {
    EXPECT_TRUE(fs::exists(fs::path(kDefaultShmDir) / l)) << "kill -9 should leave " << l;
  }
  r = RemoveStaleShmFiles(kDefaultShmDir, kNoMinAge);
  for (const std::string& l : locks) {
    const std::string base = l.substr(0, l.size() - 3);
    EXPECT_FALSE(fs::exists(fs::path(kDefaultShmDir) / l)) << l << " left behind";
    // A port's segment may have been opened by a live participant, which keeps the port's lock:
    // only check the groups whose every lock was the child's.
    if (!fs::exists(fs::path(kDefaultShmDir) / (base + "_el")) &&
        !fs::exists(fs::path(kDefaultShmDir) / (base + "_sl"))) {
      EXPECT_FALSE(fs::exists(fs::path(kDefaultShmDir) / base)) << base << " left behind";
      EXPECT_FALSE(fs::exists(fs::path(kDefaultShmDir) / ("sem." + base + "_mutex")));
    }
  }
}

// Not a test on its own: the child process of the test above (skipped unless it is that child).
TEST(ShmCleanupChild, HoldAParticipantUntilKilled) {
  const char* ready = std::getenv(kChildEnv);
  if (ready == nullptr) GTEST_SKIP() << "runs only as the child of RemovesWhatAKilled...";
  namespace fdds = eprosima::fastdds::dds;
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  // Its own domain, away from the other tests' (ctest runs them in parallel).
  fdds::DomainParticipant* p = fdds::DomainParticipantFactory::get_instance()->create_participant(
      200 + ::getpid() % 30, qos);
  ASSERT_NE(p, nullptr);
  std::ofstream(ready) << "ready";
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}

}  // namespace
}  // namespace skein::dds
