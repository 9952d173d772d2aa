#include "skein/dds/link_dst_filter.h"

#include <atomic>
#include <charconv>
#include <new>
#include <string_view>

#include <fastdds/dds/topic/IContentFilter.hpp>

namespace skein::dds {
namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

// RTPS encapsulation identifiers (DDS-XTypes 1.3, 7.6.3.1.2) of the layouts ReadLinkSampleDst
// understands: CDR (XCDR1) and PLAIN_CDR2, big and little endian.
constexpr std::uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001, kCdr2Be = 0x0006, kCdr2Le = 0x0007;
constexpr std::size_t kHeaderBytes = 4, kDstOffset = kHeaderBytes + 4;

class LinkDstFilter final : public fdds::IContentFilter {
 public:
  explicit LinkDstFilter(std::uint32_t dst) : dst_(dst) {}
  void set_dst(std::uint32_t dst) { dst_.store(dst, std::memory_order_relaxed); }

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    const std::optional<std::uint32_t> dst = ReadLinkSampleDst(payload.data, payload.length);
    return !dst || *dst == dst_.load(std::memory_order_relaxed);
  }

 private:
  std::atomic<std::uint32_t> dst_;
};

std::optional<std::uint32_t> ParseId(const char* text) {
  if (text == nullptr) return std::nullopt;
  const std::string_view s(text);
  std::uint32_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

class Factory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const fdds::TopicDataType*,
                                     const char* expression, const ParameterSeq& parameters,
                                     fdds::IContentFilter*& filter) override {
    // expression is nullptr when only the parameters of an existing filter change.
    if (expression != nullptr && std::string_view(expression) != kLinkDstExpression) {
      return ReturnCode::RETCODE_BAD_PARAMETER;
    }
    if (parameters.length() != 1) return ReturnCode::RETCODE_BAD_PARAMETER;
    const std::optional<std::uint32_t> dst = ParseId(parameters[0]);
    if (!dst) return ReturnCode::RETCODE_BAD_PARAMETER;
    if (filter == nullptr) {
      // Called on a middleware thread when a remote reader is discovered: report, never throw.
      try {
        filter = new LinkDstFilter(*dst);
      } catch (const std::bad_alloc&) {
        return ReturnCode::RETCODE_OUT_OF_RESOURCES;
      }
    } else {
      static_cast<LinkDstFilter*>(filter)->set_dst(*dst);
    }
    return ReturnCode::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char*, fdds::IContentFilter* filter) override {
    delete static_cast<LinkDstFilter*>(filter);
    return ReturnCode::RETCODE_OK;
  }
};

}  // namespace

std::optional<std::uint32_t> ReadLinkSampleDst(const unsigned char* data, std::size_t length) {
  if (data == nullptr || length < kDstOffset + 4) return std::nullopt;
  const auto id = static_cast<std::uint16_t>((data[0] << 8) | data[1]);
  bool little = false;
  if (id == kCdrLe || id == kCdr2Le) {
    little = true;
  } else if (id != kCdrBe && id != kCdr2Be) {
    return std::nullopt;
  }
  const unsigned char* b = data + kDstOffset;
  if (little) {
    return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
           static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
  }
  return static_cast<std::uint32_t>(b[3]) | static_cast<std::uint32_t>(b[2]) << 8 |
         static_cast<std::uint32_t>(b[1]) << 16 | static_cast<std::uint32_t>(b[0]) << 24;
}

fdds::IContentFilterFactory& LinkDstFilterFactory() {
  static Factory factory;
  return factory;
}

}  // namespace skein::dds
