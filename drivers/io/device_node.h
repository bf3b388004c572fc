// Whether an account can open a device node (/dev/ttyACM0, /dev/hidraw3)
// for reading and writing, and what to do when it cannot: the first hour
// with real hardware goes to permissions, not protocols.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::io {

/// An account: the process's own, or another one to check for (an
/// administrator checking the operator's access).
struct Credentials {
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  ///< supplementary groups, the primary included
  std::string name;           ///< the login name, or the number as text

  static Credentials Current();
  /// A login name or a numeric uid (which need not have a passwd entry).
  static Result<Credentials> ForUser(std::string_view name_or_uid);
  bool InGroup(gid_t g) const;
};

struct NodeAccess {
  enum class Verdict { kOk, kMissing, kNotADevice, kDenied };
  Verdict verdict = Verdict::kOk;
  std::string path;
  std::string group;      ///< the node's group name ("dialout"), or its number
  std::string owner;      ///< the node's owner name, or its number
  unsigned mode = 0;      ///< permission bits, e.g. 0660
  bool in_group = false;  ///< the account is in the node's group
  std::string detail;     ///< errno text for kMissing / a denied check
};

/// Checks `path`. Without `who`, the process's own access (access(2), which
/// also honours ACLs); with it, the classic owner/group/other bits for that
/// account (uid 0 may do anything, as the kernel lets it).
NodeAccess CheckNodeAccess(const std::string& path,
                           const std::optional<Credentials>& who = std::nullopt);

/// One line: what is wrong and the fix (the dialout group, or the udev rule
/// shipped in datasets/udev/99-samara.rules). Empty for kOk.
std::string DescribeNodeProblem(const NodeAccess& access, const Credentials& who);

}  // namespace samara::io
