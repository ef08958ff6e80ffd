#pragma once
// A raw Fast DDS participant with the runtime's default transport (shared memory + UDP restricted
// to 127.0.0.1, no multicast, loopback discovery peer), for the benchmarks that measure against
// raw DDS or probe a running vehicle from outside the runtime.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <memory>

namespace fusion::bench {

inline eprosima::fastdds::dds::DomainParticipant* createLoopbackParticipant(int domain) {
  namespace fdds = eprosima::fastdds::dds;
  fdds::DomainParticipantQos q = fdds::PARTICIPANT_QOS_DEFAULT;
  q.transport().use_builtin_transports = false;
  q.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->maxInitialPeersRange = 32;
  q.transport().user_transports.push_back(udp);
  auto& b = q.wire_protocol().builtin;
  b.metatrafficMulticastLocatorList.clear();
  eprosima::fastrtps::rtps::Locator_t peer, meta;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  eprosima::fastrtps::rtps::IPLocator::setIPv4(meta, "127.0.0.1");
  b.initialPeersList.push_back(peer);
  b.metatrafficUnicastLocatorList.push_back(meta);
  // No user-data locator list: Fast DDS then announces shared memory beside the whitelisted UDP
  // interface, as the runtime's participant does (participant.cpp).
  return fdds::DomainParticipantFactory::get_instance()->create_participant(domain, q);
}

}  // namespace fusion::bench
