#include "common/tools/crtp_command.h"

#include <iomanip>
#include <iostream>
#include <sstream>
#include <variant>

#include "skein/cli/app.h"
#include "skein/crtp/generic_commander.h"
#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/localization.h"
#include "skein/crtp/memory.h"

namespace skein::tools {
namespace {

using crtp::Packet;

// --- The command line ---------------------------------------------------------------------------

CLI::App* AddEncodeCommand(CLI::App& encode, CrtpOptions* o, const char* name, const char* help,
                           EncodeKind kind) {
  CLI::App* sub = encode.add_subcommand(name, help);
  sub->callback([o, kind] { o->kind = kind; });
  return sub;
}

void AddGroup(CLI::App* sub, EncodeOptions* e) {
  sub->add_option("--group", e->group_mask, "group mask (0 = every Crazyflie)")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
}
void AddFloat(CLI::App* sub, const char* name, float* value, const char* help) {
  sub->add_option(name, *value, help)->capture_default_str();
}
void AddXyz(CLI::App* sub, EncodeOptions* e) {
  AddFloat(sub, "--x", &e->x_m, "x (m)");
  AddFloat(sub, "--y", &e->y_m, "y (m)");
  AddFloat(sub, "--z", &e->z_m, "z (m)");
}
void AddVertical(CLI::App* sub, EncodeOptions* e) {
  AddGroup(sub, e);
  AddFloat(sub, "--height", &e->height_m, "absolute target height (m)");
  AddFloat(sub, "--duration", &e->duration_s, "time to reach it (s)");
  AddFloat(sub, "--yaw", &e->yaw_rad, "target yaw (rad)");
  sub->add_flag("--use-current-yaw", e->use_current_yaw, "keep the current yaw, ignore --yaw");
}

// --- Describing packets ------------------------------------------------------------------------

const char* PortName(crtp::Port port) {
  switch (port) {
    case crtp::Port::kMem:
      return "memory";
    case crtp::Port::kLocalization:
      return "localization";
    case crtp::Port::kCommanderGeneric:
      return "generic commander";
    case crtp::Port::kSetpointHighLevel:
      return "high-level commander";
    default:
      return nullptr;
  }
}

std::string Hex8(unsigned v) {
  std::ostringstream s;
  s << "0x" << std::hex << std::uppercase << std::setw(2) << std::setfill('0') << v;
  return s.str();
}
const char* Bool(bool b) { return b ? "true" : "false"; }
std::string Xyz(const std::array<float, 3>& v, const char* unit) {
  std::ostringstream s;
  s << '(' << v[0] << ", " << v[1] << ", " << v[2] << ") " << unit;
  return s.str();
}
std::string Quat(const crtp::Quaternion& q) {
  std::ostringstream s;
  s << "(x " << q.x << ", y " << q.y << ", z " << q.z << ", w " << q.w << ')';
  return s.str();
}

template <crtp::HighLevelCommandId kId>
void Describe(std::ostream& s, const crtp::VerticalCommand<kId>& c) {
  s << (kId == crtp::HighLevelCommandId::kTakeoff2 ? "TAKEOFF_2" : "LAND_2")
    << " group_mask=" << Hex8(c.group_mask) << " height=" << c.height_m << " m yaw=" << c.yaw_rad
    << " rad use_current_yaw=" << Bool(c.use_current_yaw) << " duration=" << c.duration_s << " s";
}
void Describe(std::ostream& s, const crtp::Stop& c) {
  s << "STOP group_mask=" << Hex8(c.group_mask);
}
void Describe(std::ostream& s, const crtp::GoTo2& c) {
  s << "GO_TO_2 group_mask=" << Hex8(c.group_mask) << " relative=" << Bool(c.relative)
    << " linear=" << Bool(c.linear) << " x=" << c.x_m << " m y=" << c.y_m << " m z=" << c.z_m
    << " m yaw=" << c.yaw_rad << " rad duration=" << c.duration_s << " s";
}
void Describe(std::ostream& s, const crtp::StartTrajectory2& c) {
  s << "START_TRAJECTORY_2 group_mask=" << Hex8(c.group_mask)
    << " relative_position=" << Bool(c.relative_position)
    << " relative_yaw=" << Bool(c.relative_yaw) << " reversed=" << Bool(c.reversed)
    << " trajectory_id=" << unsigned{c.trajectory_id} << " time_scale=" << c.time_scale;
}
void Describe(std::ostream& s, const crtp::DefineTrajectory& c) {
  s << "DEFINE_TRAJECTORY trajectory_id=" << unsigned{c.trajectory_id}
    << " location=" << (c.location == crtp::TrajectoryLocation::kMemory ? "memory" : "invalid")
    << " type=" << (c.type == crtp::TrajectoryType::kPoly4d ? "poly4d" : "poly4d_compressed")
    << " offset=" << c.offset_bytes << " B pieces=" << unsigned{c.num_pieces};
}
void Describe(std::ostream& s, const crtp::HighLevelReply& r) {
  s << "reply to command " << unsigned{r.command_id} << " result=" << unsigned{r.result};
  switch (r.result) {
    case crtp::kHighLevelOk:
      s << " (ok)";
      break;
    case crtp::kHighLevelPlannerRefused:
      s << " (planner refused)";
      break;
    case crtp::kHighLevelENOEXEC:
      s << " (ENOEXEC)";
      break;
    case crtp::kHighLevelEBUSY:
      s << " (EBUSY)";
      break;
    default:
      break;
  }
}

void Describe(std::ostream& s, const crtp::StopSetpoint&) { s << "STOP setpoint (motors off)"; }
void Describe(std::ostream& s, const crtp::PositionSetpoint& c) {
  s << "POSITION setpoint x=" << c.x_m << " m y=" << c.y_m << " m z=" << c.z_m
    << " m yaw=" << c.yaw_deg << " deg";
}
void Describe(std::ostream& s, const crtp::FullStateSetpoint& c) {
  s << "FULL_STATE setpoint p=" << Xyz(c.p_m, "m") << " v=" << Xyz(c.v_m_s, "m/s")
    << " a=" << Xyz(c.a_m_s2, "m/s^2") << " q=" << Quat(c.attitude)
    << " rates=" << Xyz(c.rate_rad_s, "rad/s");
}
void Describe(std::ostream& s, const crtp::NotifySetpointsStop& c) {
  s << "NOTIFY_SETPOINTS_STOP remain_valid=" << c.remain_valid_ms << " ms";
}

void Describe(std::ostream& s, const crtp::ExternalPosition& m) {
  s << "EXT_POSITION x=" << m.x_m << " m y=" << m.y_m << " m z=" << m.z_m << " m";
}
void Describe(std::ostream& s, const crtp::ExternalPose& m) {
  s << "EXT_POSE x=" << m.x_m << " m y=" << m.y_m << " m z=" << m.z_m
    << " m q=" << Quat(m.attitude);
}
void Describe(std::ostream& s, const crtp::ExternalPositionPacked& m) {
  s << "EXT_POSITION_PACKED";
  for (const auto& item : m.items)
    s << " [id " << unsigned{item.id} << ' ' << Xyz(item.p_m, "m") << ']';
}
void Describe(std::ostream& s, const crtp::ExternalPosePacked& m) {
  s << "EXT_POSE_PACKED";
  for (const auto& item : m.items) {
    s << " [id " << unsigned{item.id} << ' ' << Xyz(item.p_m, "m") << " q=" << Quat(item.attitude)
      << ']';
  }
}

void Describe(std::ostream& s, const crtp::MemGetCountRequest&) { s << "GET_COUNT"; }
void Describe(std::ostream& s, const crtp::MemGetInfoRequest& r) {
  s << "GET_INFO mem_id=" << unsigned{r.mem_id};
}
void Describe(std::ostream& s, const crtp::MemReadRequest& r) {
  s << "READ mem_id=" << unsigned{r.mem_id} << " address=" << r.address
    << " length=" << unsigned{r.length_bytes} << " B";
}
void Describe(std::ostream& s, const crtp::MemWriteRequest& r) {
  s << "WRITE mem_id=" << unsigned{r.mem_id} << " address=" << r.address
    << " data=" << crtp::ToHex(r.data) << " (" << r.data.size() << " B)";
}
void Describe(std::ostream& s, const crtp::MemGetCountReply& r) {
  s << "GET_COUNT reply count=" << unsigned{r.count};
}
void Describe(std::ostream& s, const crtp::MemGetInfoReply& r) {
  s << "GET_INFO reply mem_id=" << unsigned{r.mem_id} << " type=" << Hex8(r.type)
    << (r.type == crtp::kMemTypeTrajectory ? " (trajectory)" : "") << " size=" << r.size_bytes
    << " B serial=" << crtp::ToHex(r.serial);
}
void Describe(std::ostream& s, const crtp::MemReadReply& r) {
  s << "READ reply mem_id=" << unsigned{r.mem_id} << " address=" << r.address
    << " status=" << unsigned{r.status} << " data=" << crtp::ToHex(r.data) << " (" << r.data.size()
    << " B)";
}
void Describe(std::ostream& s, const crtp::MemWriteReply& r) {
  s << "WRITE reply mem_id=" << unsigned{r.mem_id} << " address=" << r.address
    << " status=" << unsigned{r.status};
}

template <class Variant>
void DescribeVariant(std::ostream& s, const Variant& v) {
  std::visit([&s](const auto& x) { Describe(s, x); }, v);
}

// Writes the decoded fields; false if the codec does not know this port in this direction.
bool DescribeKnown(std::ostream& s, const Packet& p, bool from_crazyflie) {
  switch (p.port()) {
    case crtp::Port::kSetpointHighLevel:
      if (from_crazyflie) {
        Describe(s, crtp::DecodeHighLevelReply(p));
      } else {
        DescribeVariant(s, crtp::DecodeHighLevelCommand(p));
      }
      return true;
    case crtp::Port::kMem:
      if (from_crazyflie) {
        DescribeVariant(s, crtp::DecodeMemReply(p));
      } else {
        DescribeVariant(s, crtp::DecodeMemRequest(p));
      }
      return true;
    case crtp::Port::kCommanderGeneric:
      if (from_crazyflie) return false;
      DescribeVariant(s, crtp::DecodeGenericCommand(p));
      return true;
    case crtp::Port::kLocalization:
      if (from_crazyflie) return false;
      DescribeVariant(s, crtp::DecodeLocalization(p));
      return true;
    default:
      return false;
  }
}

}  // namespace

void AddCrtpOptions(CLI::App& app, CrtpOptions* o) {
  app.require_subcommand(1);
  EncodeOptions* e = &o->encode;
  CLI::App* encode = app.add_subcommand("encode", "print a command's CRTP packet as hex");
  encode->require_subcommand(1);

  AddVertical(AddEncodeCommand(*encode, o, "takeoff2", "high-level take-off (TAKEOFF_2)",
                               EncodeKind::kTakeoff2),
              e);
  AddVertical(
      AddEncodeCommand(*encode, o, "land2", "high-level landing (LAND_2)", EncodeKind::kLand2), e);

  CLI::App* goto2 =
      AddEncodeCommand(*encode, o, "goto2", "high-level go-to (GO_TO_2)", EncodeKind::kGoTo2);
  AddGroup(goto2, e);
  AddXyz(goto2, e);
  AddFloat(goto2, "--yaw", &e->yaw_rad, "yaw (rad)");
  AddFloat(goto2, "--duration", &e->duration_s, "time to get there (s)");
  goto2->add_flag("--relative", e->relative, "x, y, z, yaw relative to the current setpoint");
  goto2->add_flag("--linear", e->linear, "linear interpolation instead of a smooth polynomial");

  CLI::App* start =
      AddEncodeCommand(*encode, o, "start-traj2", "start a defined trajectory (START_TRAJECTORY_2)",
                       EncodeKind::kStartTrajectory2);
  AddGroup(start, e);
  start->add_option("--id", e->trajectory_id, "trajectory id")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
  AddFloat(start, "--time-scale", &e->time_scale, "time factor (> 1 slower)");
  start->add_flag("--relative-position", e->relative_position, "start from the current position");
  start->add_flag("--relative-yaw", e->relative_yaw, "align to the current yaw");
  start->add_flag("--reversed", e->reversed, "fly it backwards");

  CLI::App* define = AddEncodeCommand(*encode, o, "define-traj",
                                      "name pieces in trajectory memory (DEFINE_TRAJECTORY)",
                                      EncodeKind::kDefineTrajectory);
  define->add_option("--id", e->trajectory_id, "trajectory id")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
  define->add_option("--offset", e->offset_bytes, "byte offset of the first piece in memory")
      ->capture_default_str();
  define->add_option("--pieces", e->num_pieces, "number of pieces")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
  define->add_flag("--compressed", e->compressed, "compressed pieces instead of poly4d");

  AddGroup(
      AddEncodeCommand(*encode, o, "stop", "high-level stop, motors off (STOP)", EncodeKind::kStop),
      e);

  CLI::App* position = AddEncodeCommand(*encode, o, "position-setpoint",
                                        "streaming position setpoint (generic type 7)",
                                        EncodeKind::kPositionSetpoint);
  AddXyz(position, e);
  AddFloat(position, "--yaw-deg", &e->yaw_deg, "yaw (degrees, as this setpoint takes it)");

  AddEncodeCommand(*encode, o, "stop-setpoint", "streaming stop setpoint, motors off (type 0)",
                   EncodeKind::kStopSetpoint);

  CLI::App* notify =
      AddEncodeCommand(*encode, o, "notify-stop", "hand control back to the high-level commander",
                       EncodeKind::kNotifyStop);
  notify->add_option("--remain-valid-ms", e->remain_valid_ms, "ignored by current firmware (ms)")
      ->capture_default_str();

  AddXyz(AddEncodeCommand(*encode, o, "extpos", "external position (localization channel 0)",
                          EncodeKind::kExtPos),
         e);

  CLI::App* decode = app.add_subcommand("decode", "print a CRTP packet's fields");
  decode->callback([o] { o->decode = true; });
  decode->add_option("hex", o->hex, "the packet in hex, header byte first")->required();
  decode->add_flag("--from-cf", o->from_crazyflie,
                   "the packet came from the Crazyflie (replies on ports 4 and 8)");
}

Packet BuildPacket(EncodeKind kind, const EncodeOptions& options) {
  const auto group = static_cast<std::uint8_t>(options.group_mask);
  const auto vertical = [&](auto command) {
    command.group_mask = group;
    command.height_m = options.height_m;
    command.yaw_rad = options.yaw_rad;
    command.use_current_yaw = options.use_current_yaw;
    command.duration_s = options.duration_s;
    return crtp::EncodeHighLevelCommand(command);
  };
  switch (kind) {
    case EncodeKind::kTakeoff2:
      return vertical(crtp::Takeoff2{});
    case EncodeKind::kLand2:
      return vertical(crtp::Land2{});
    case EncodeKind::kGoTo2:
      return crtp::EncodeHighLevelCommand(crtp::GoTo2{group, options.relative, options.linear,
                                                      options.x_m, options.y_m, options.z_m,
                                                      options.yaw_rad, options.duration_s});
    case EncodeKind::kStartTrajectory2:
      return crtp::EncodeHighLevelCommand(crtp::StartTrajectory2{
          group, options.relative_position, options.relative_yaw, options.reversed,
          static_cast<std::uint8_t>(options.trajectory_id), options.time_scale});
    case EncodeKind::kDefineTrajectory:
      return crtp::EncodeHighLevelCommand(crtp::DefineTrajectory{
          static_cast<std::uint8_t>(options.trajectory_id), crtp::TrajectoryLocation::kMemory,
          options.compressed ? crtp::TrajectoryType::kPoly4dCompressed
                             : crtp::TrajectoryType::kPoly4d,
          options.offset_bytes, static_cast<std::uint8_t>(options.num_pieces)});
    case EncodeKind::kStop:
      return crtp::EncodeHighLevelCommand(crtp::Stop{group});
    case EncodeKind::kPositionSetpoint:
      return crtp::EncodeGenericCommand(
          crtp::PositionSetpoint{options.x_m, options.y_m, options.z_m, options.yaw_deg});
    case EncodeKind::kStopSetpoint:
      return crtp::EncodeGenericCommand(crtp::StopSetpoint{});
    case EncodeKind::kNotifyStop:
      return crtp::EncodeGenericCommand(crtp::NotifySetpointsStop{options.remain_valid_ms});
    case EncodeKind::kExtPos:
      return crtp::EncodeLocalization(
          crtp::ExternalPosition{options.x_m, options.y_m, options.z_m});
    case EncodeKind::kNone:
      break;
  }
  throw cli::UsageError("no encode command given");
}

std::string DescribePacket(const Packet& packet, bool from_crazyflie) {
  std::ostringstream s;
  const auto port = static_cast<unsigned>(packet.port());
  s << "port " << port;
  if (const char* name = PortName(packet.port())) s << " (" << name << ')';
  s << ", channel " << unsigned{packet.channel()} << ": ";
  std::ostringstream fields;
  if (DescribeKnown(fields, packet, from_crazyflie)) {
    s << fields.str();
  } else {
    s << "payload " << (packet.payload_size() == 0 ? "(empty)" : crtp::ToHex(packet.payload()));
  }
  return s.str();
}

int RunCrtp(const CrtpOptions& o, std::ostream& out) {
  if (o.decode) {
    const Packet packet = Packet::FromWire(crtp::FromHex(o.hex));
    out << DescribePacket(packet, o.from_crazyflie) << '\n';
  } else {
    out << crtp::ToHex(BuildPacket(o.kind, o.encode).ToWire()) << '\n';
  }
  return cli::kExitOk;
}

int CrtpMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<CrtpOptions>(
      argc, argv, "skein-crtp",
      "Crazyflie CRTP packets: encode a command to hex, or decode hex to its fields.",
      AddCrtpOptions, [](const CrtpOptions& o) { return RunCrtp(o, std::cout); });
}

}  // namespace skein::tools
