// Internal to io/net: IPv4 name resolution shared by the UDP and TCP code.
#pragma once

#include <netinet/in.h>

#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::io::internal {

Result<sockaddr_in> ResolveIpv4(std::string_view host, uint16_t port);
std::string FormatAddress(const sockaddr_in& addr);
uint16_t BoundPort(int fd);

}  // namespace samara::io::internal
