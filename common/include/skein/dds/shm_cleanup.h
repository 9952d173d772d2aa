#pragma once
/// @file
/// Removal of the Fast DDS shared-memory files that a killed process (kill -9) left in /dev/shm,
/// keeping every file whose owner is still alive, and the choice (and reservation among processes
/// starting together) of a participant id whose ports no dead listener left behind. No Fast DDS
/// includes: it works on the names.
///
/// What Fast DDS 2.9 leaves there (domain name "fastrtps", the default of the SHM transport;
/// src/cpp/rtps/transport/shared_mem/SharedMemManager.hpp and SharedMemGlobal.hpp):
/// - a participant's segment `fastrtps_<hex uuid>`, with the lock file `fastrtps_<uuid>_el` that
///   the owner holds with flock(LOCK_EX) for the segment's lifetime (RobustExclusiveLock);
/// - a listening port `fastrtps_port<id>`, its named mutex `sem.fastrtps_port<id>_mutex`, and the
///   lock file of its listener(s): `fastrtps_port<id>_el` (flock LOCK_EX, an exclusive listener)
///   or `fastrtps_port<id>_sl` (flock LOCK_SH, shared listeners; RobustSharedLock).
/// flock locks die with their process, so a lock file that can be locked exclusively has no live
/// owner: that is Fast DDS's own zombie test (Port::is_zombie, SegmentWrapper::check_alive).

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace skein::dds {

/// How old a lock file must be before RemoveStaleShmFiles may treat it as stale.
inline constexpr std::chrono::milliseconds kDefaultShmMinAge{2000};

/// Fast DDS's shared-memory directory on Linux.
inline constexpr const char* kDefaultShmDir = "/dev/shm";

/// What RemoveStaleShmFiles found, as file names inside the directory.
struct ShmCleanupReport {
  std::vector<std::string> removed;  ///< files of dead owners, now deleted
  std::vector<std::string> live;     ///< lock files still held by a live process (kept)
  std::vector<std::string> failed;   ///< stale files that could not be deleted (e.g. EACCES)
  std::vector<std::string> mapped;   ///< dead owners' segments a live process still maps (kept)
};

/// Removes, in `dir`, the Fast DDS files whose owner process is gone. A group is the segment or
/// port `fastrtps_<base>` together with `fastrtps_<base>_el`, `fastrtps_<base>_sl` and
/// `sem.fastrtps_<base>_mutex`; it is stale when it has at least one lock file (`_el`/`_sl`) and
/// every one of them can be locked with flock(LOCK_EX | LOCK_NB). The locks are held while the
/// group's files are deleted (lock files last), so a process starting at that moment sees the
/// group as taken, not half-deleted. Files without a lock file (a port whose listeners closed
/// cleanly: Fast DDS reuses it, and a live writer may still map it) and any other name are left
/// alone. A group with a lock file younger than `min_age` is left alone too: Fast DDS
/// creates a lock file (open O_CREAT) a moment before it flocks it, and a process starting right
/// then must not lose its files. A stale group whose segment a live process still maps
/// (/proc/<pid>/maps: a sender still writing into a dead listener's port) is kept as well. Never
/// throws; a missing `dir` gives an empty report.
ShmCleanupReport RemoveStaleShmFiles(const std::filesystem::path& dir = kDefaultShmDir,
                                     std::chrono::milliseconds min_age = kDefaultShmMinAge);

/// The RTPS port numbering (Fast DDS's PortParameters): a participant `id` of domain `d` listens on
/// base + domain_gain·d + participant_gain·id + offset (metatraffic and user unicast).
struct ShmPortNumbers {
  int base = 7400;
  int domain_gain = 250;
  int participant_gain = 2;
  int offset_metatraffic_unicast = 10;
  int offset_user_unicast = 11;
};

/// Participant ids a swarm on one host may take. Ids from 120 on have ports in the next domain's
/// range (domain_gain 250 / participant_gain 2, less the offsets), so a swarm of more than 120
/// participants in domain d must leave domain d + 1 unused on that host. With -1 (none free), Fast
/// DDS picks an id itself, counting from 0 in each process, and a 121st participant (the ground
/// station of 128 agents, the last to start) then announced ports another participant owned and
/// matched nobody.
inline constexpr int kMaxShmParticipantId = 239;

/// A participant id this process holds: a flock(LOCK_EX) on
/// `<dir>/skein_participant_d<domain>_<id>.lock` for the reservation's lifetime, released by the
/// kernel if the process dies. Processes that start together all see the same ports free (Fast
/// DDS makes its lock files only later, inside create_participant). When 130 of them picked by
/// the port lock files alone, up to 5 bound no unicast port of their own (`ss -uanp`) and
/// never received the mission; with the reservation, none. The lock files are never deleted
/// (unlinking a locked file lets two processes hold "the same" lock); they are empty. Move-only.
class ShmParticipantIdReservation {
 public:
  ShmParticipantIdReservation() = default;
  ShmParticipantIdReservation(int id, int lock_fd) : id_(id), lock_fd_(lock_fd) {}
  ShmParticipantIdReservation(ShmParticipantIdReservation&& o) noexcept;
  ShmParticipantIdReservation& operator=(ShmParticipantIdReservation&& o) noexcept;
  ~ShmParticipantIdReservation();
  /// The id, or -1 if none was free.
  int id() const { return id_; }

 private:
  int id_ = -1;
  int lock_fd_ = -1;
};

/// The lowest participant id, 0..max_id, neither of whose unicast ports in `dir` has a lock file
/// (`_el`/`_sl`) and which no other live process has reserved here, reserved; id -1 if there is
/// none (or `dir` cannot hold lock files). Fast DDS's own choice reuses a dead listener's port,
/// whose lock is free; a live sender that cached that port (and missed the death) then writes into
/// the one the new participant replaced, and never reaches it. A port without a lock file (closed
/// cleanly) is fine to reuse. Never throws.
ShmParticipantIdReservation ReserveShmParticipantId(const std::filesystem::path& dir, int domain_id,
                                                    const ShmPortNumbers& ports = {},
                                                    int max_id = kMaxShmParticipantId);

}  // namespace skein::dds
