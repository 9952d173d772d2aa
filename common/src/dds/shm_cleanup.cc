#include "skein/dds/shm_cleanup.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>
#include <utility>

namespace skein::dds {
namespace {

constexpr std::string_view kPrefix = "fastrtps_";
constexpr std::string_view kLockSuffixes[] = {"_el", "_sl"};

bool IsHex(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    if (!hex) return false;
  }
  return true;
}

bool IsDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

/// `<uuid>` of a segment or `port<id>` of a port: the part between "fastrtps_" and a lock suffix.
bool IsGroupBase(std::string_view base) {
  if (base.substr(0, 4) == "port") return IsDigits(base.substr(4));
  return IsHex(base);
}

/// An open lock file; closing it releases our flock.
struct HeldLock {
  int fd = -1;
  HeldLock() = default;
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;
  HeldLock(HeldLock&& o) noexcept : fd(o.fd) { o.fd = -1; }
  ~HeldLock() {
    if (fd >= 0) ::close(fd);
  }
};

enum class LockState { kFree, kHeld, kGone };

/// Tries flock(LOCK_EX | LOCK_NB) on `path` without creating it: kFree (we now hold it), kHeld (a
/// live process holds it, shared or exclusive), kGone (the file vanished or cannot be opened).
LockState TryLock(const std::filesystem::path& path, HeldLock* out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return LockState::kGone;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    return err == EWOULDBLOCK ? LockState::kHeld : LockState::kGone;
  }
  out->fd = fd;
  return LockState::kFree;
}

// Names of the files in `dir` that a live process maps, from every readable /proc/<pid>/maps
// (another user's are not readable, and that user's files are not ours to delete anyway).
std::set<std::string> MappedNames(const std::filesystem::path& dir) {
  std::set<std::string> names;
  const std::string prefix = dir.string() + "/";
  constexpr std::string_view kDeleted = " (deleted)";
  std::error_code ec;
  for (std::filesystem::directory_iterator it("/proc", ec), end; !ec && it != end;
       it.increment(ec)) {
    if (!IsDigits(it->path().filename().string())) continue;
    std::ifstream maps(it->path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const std::size_t at = line.find(prefix);
      if (at == std::string::npos) continue;
      std::string_view path(line);
      path.remove_prefix(at + prefix.size());
      if (path.ends_with(kDeleted)) continue;  // unlinked: not the file that is there now
      names.emplace(path);
    }
  }
  return names;
}

}  // namespace

ShmCleanupReport RemoveStaleShmFiles(const std::filesystem::path& dir,
                                     std::chrono::milliseconds min_age) {
  ShmCleanupReport report;
  std::optional<std::set<std::string>> mapped;  // read once, when a stale group is first found
  std::error_code ec;
  // base -> its lock file names present in the directory.
  std::map<std::string, std::vector<std::string>> groups;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, kPrefix.size(), kPrefix) != 0) continue;
    for (std::string_view suffix : kLockSuffixes) {
      if (name.size() <= kPrefix.size() + suffix.size()) continue;
      if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      const std::string base =
          name.substr(kPrefix.size(), name.size() - kPrefix.size() - suffix.size());
      if (IsGroupBase(base)) groups[base].push_back(name);
    }
  }
  for (const auto& [base, locks] : groups) {
    bool fresh = false;
    for (const std::string& lock : locks) {
      std::error_code time_ec;
      const auto written = std::filesystem::last_write_time(dir / lock, time_ec);
      fresh = fresh || (!time_ec && min_age.count() > 0 &&
                        std::filesystem::file_time_type::clock::now() - written < min_age);
    }
    if (fresh) continue;  // perhaps created but not yet flocked by a starting process
    std::vector<HeldLock> held;
    bool alive = false;
    for (const std::string& lock : locks) {
      HeldLock h;
      const LockState state = TryLock(dir / lock, &h);
      if (state == LockState::kHeld) {
        alive = true;
        report.live.push_back(lock);
      } else if (state == LockState::kFree) {
        held.push_back(std::move(h));
      }
    }
    if (alive || held.empty()) continue;  // a live owner, or the files went away meanwhile
    const std::string segment = std::string(kPrefix) + base;
    if (!mapped) mapped = MappedNames(dir);
    if (mapped->count(segment) != 0) {
      // A dead listener's port that a live sender still writes into: replacing it would leave
      // that sender writing into the unlinked old one (Fast DDS caches opened ports), and its
      // id, whose lock file stays, is not given to a new participant (ReserveShmParticipantId).
      report.mapped.push_back(segment);
      continue;
    }
    std::vector<std::string> files = {segment, "sem." + segment + "_mutex"};
    files.insert(files.end(), locks.begin(), locks.end());  // lock files last
    for (const std::string& f : files) {
      std::error_code rm;
      if (std::filesystem::remove(dir / f, rm)) {
        report.removed.push_back(f);
      } else if (rm) {
        report.failed.push_back(f);
      }
    }
  }
  return report;
}

namespace {

// Neither of participant `id`'s unicast ports in `dir` has a lock file.
bool UnicastPortsFree(const std::filesystem::path& dir, int domain_id, const ShmPortNumbers& ports,
                      int id) {
  std::error_code ec;
  const auto has_lock = [&](long port) {
    const std::string base = std::string(kPrefix) + "port" + std::to_string(port);
    for (std::string_view suffix : kLockSuffixes) {
      if (std::filesystem::exists(dir / (base + std::string(suffix)), ec)) return true;
    }
    return false;
  };
  const long first = static_cast<long>(ports.base) +
                     static_cast<long>(ports.domain_gain) * domain_id +
                     static_cast<long>(ports.participant_gain) * id;
  return !has_lock(first + ports.offset_metatraffic_unicast) &&
         !has_lock(first + ports.offset_user_unicast);
}

}  // namespace

ShmParticipantIdReservation::ShmParticipantIdReservation(ShmParticipantIdReservation&& o) noexcept
    : id_(std::exchange(o.id_, -1)), lock_fd_(std::exchange(o.lock_fd_, -1)) {}

ShmParticipantIdReservation& ShmParticipantIdReservation::operator=(
    ShmParticipantIdReservation&& o) noexcept {
  if (this != &o) {
    if (lock_fd_ >= 0) close(lock_fd_);
    id_ = std::exchange(o.id_, -1);
    lock_fd_ = std::exchange(o.lock_fd_, -1);
  }
  return *this;
}

ShmParticipantIdReservation::~ShmParticipantIdReservation() {
  if (lock_fd_ >= 0) close(lock_fd_);  // releases the flock
}

ShmParticipantIdReservation ReserveShmParticipantId(const std::filesystem::path& dir, int domain_id,
                                                    const ShmPortNumbers& ports, int max_id) {
  for (int id = 0; id <= max_id; ++id) {
    if (!UnicastPortsFree(dir, domain_id, ports, id)) continue;
    const std::filesystem::path lock = dir / ("skein_participant_d" + std::to_string(domain_id) +
                                              "_" + std::to_string(id) + ".lock");
    const int fd = open(lock.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) return {};
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) return {id, fd};
    close(fd);  // another live process holds this id
  }
  return {};
}

}  // namespace skein::dds
