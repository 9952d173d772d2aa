#pragma once
/// @file
/// The content filter behind each agent's "dst = %0" ContentFilteredTopic on link samples. It reads
/// dst straight from the serialized LinkSample, where Fast DDS's default (DDSSQL) filter would
/// deserialise every sample into DynamicData, once per sample and matched reader, on netem's
/// writer.

#include <cstddef>
#include <cstdint>
#include <optional>

#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace skein::dds {

/// The filter class name every skein participant registers (Participant's constructor).
constexpr const char* kLinkDstFilterClass = "SKEIN_LINK_DST";
/// The one expression the class accepts; its parameter %0 is the receiving agent's id.
constexpr const char* kLinkDstExpression = "dst = %0";

/// dst of a serialized LinkSample: the 4-byte encapsulation header, then the @key fields src and
/// dst as uint32 at offsets 4 and 8 (plain CDR or XCDR2, final layout, either byte order).
/// @returns nullopt for a payload too short or in another encapsulation.
std::optional<std::uint32_t> ReadLinkSampleDst(const unsigned char* data, std::size_t length);

/// The factory of kLinkDstFilterClass. A payload it cannot read passes the filter, and the agent's
/// own check (dst == its id, or the sample is counted as spoofed) decides; the filter only saves
/// work.
eprosima::fastdds::dds::IContentFilterFactory& LinkDstFilterFactory();

}  // namespace skein::dds
