#pragma once
// Internal: Fast DDS type support for the wire types, by name.
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <string>

namespace fusion::runtime {

/// A new type support object for the named wire type; throws DdsError for an unknown name.
eprosima::fastdds::dds::TopicDataType* makeTypeSupport(const std::string& type_name);
/// A default-constructed sample of the named type, deleted by the type's own deleter.
std::shared_ptr<void> makeSample(const std::string& type_name);
/// Copies a sample of one wire type (its generated copy constructor): what a writer hands to the
/// readers of its own participant, which take no serialized payload (participant_endpoints.cpp).
using SampleCopier = std::shared_ptr<void> (*)(const void* sample);
/// The copier of the named type; throws DdsError for an unknown name.
SampleCopier sampleCopier(const std::string& type_name);
/// True (once) when a sample taken on this thread since the last call did not decode: its
/// payload was malformed, and the sample Fast DDS handed out is not to be used.
bool takeUndecodable();

}  // namespace fusion::runtime
