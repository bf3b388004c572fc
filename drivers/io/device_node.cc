#include "drivers/io/device_node.h"

#include <fmt/format.h>
#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

namespace samara::io {
namespace {

std::string GroupName(gid_t g) {
  const group* gr = ::getgrgid(g);
  return gr != nullptr ? std::string(gr->gr_name) : std::to_string(g);
}

std::string UserName(uid_t u) {
  const passwd* pw = ::getpwuid(u);
  return pw != nullptr ? std::string(pw->pw_name) : std::to_string(u);
}

std::vector<gid_t> GroupsOf(const char* name, gid_t primary) {
  int n = 64;
  std::vector<gid_t> groups(n);
  if (::getgrouplist(name, primary, groups.data(), &n) < 0) {
    groups.resize(n);
    if (::getgrouplist(name, primary, groups.data(), &n) < 0) return {primary};
  }
  groups.resize(n);
  return groups;
}

}  // namespace

Credentials Credentials::Current() {
  Credentials c;
  c.uid = ::geteuid();
  c.gid = ::getegid();
  const int n = ::getgroups(0, nullptr);
  c.groups.resize(n > 0 ? n : 0);
  if (n > 0 && ::getgroups(n, c.groups.data()) < 0) c.groups.clear();
  if (!c.InGroup(c.gid)) c.groups.push_back(c.gid);
  c.name = UserName(c.uid);
  return c;
}

Result<Credentials> Credentials::ForUser(std::string_view name_or_uid) {
  Credentials c;
  uid_t uid = 0;
  const auto [end, ec] =
      std::from_chars(name_or_uid.data(), name_or_uid.data() + name_or_uid.size(), uid);
  const bool numeric = ec == std::errc() && end == name_or_uid.data() + name_or_uid.size();
  const std::string name(name_or_uid);
  const passwd* pw = numeric ? ::getpwuid(uid) : ::getpwnam(name.c_str());
  if (pw == nullptr) {
    if (!numeric) return NotFoundError(fmt::format("no user '{}' on this host", name));
    // A bare uid without an account: its group is taken to be the same number.
    c.uid = uid;
    c.gid = static_cast<gid_t>(uid);
    c.groups = {c.gid};
    c.name = name;
    return c;
  }
  c.uid = pw->pw_uid;
  c.gid = pw->pw_gid;
  c.name = pw->pw_name;
  c.groups = GroupsOf(pw->pw_name, pw->pw_gid);
  return c;
}

bool Credentials::InGroup(gid_t g) const {
  return std::find(groups.begin(), groups.end(), g) != groups.end();
}

NodeAccess CheckNodeAccess(const std::string& path, const std::optional<Credentials>& who) {
  NodeAccess a;
  a.path = path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    a.verdict = NodeAccess::Verdict::kMissing;
    a.detail = std::strerror(errno);
    return a;
  }
  a.mode = st.st_mode & 07777;
  a.group = GroupName(st.st_gid);
  a.owner = UserName(st.st_uid);
  const Credentials me = who ? *who : Credentials::Current();
  a.in_group = me.InGroup(st.st_gid);
  if (!S_ISCHR(st.st_mode)) {
    a.verdict = NodeAccess::Verdict::kNotADevice;
    return a;
  }
  bool allowed;
  if (!who) {
    allowed = ::access(path.c_str(), R_OK | W_OK) == 0;
    if (!allowed) a.detail = std::strerror(errno);
  } else if (who->uid == 0) {
    allowed = true;
  } else {
    const unsigned shift = who->uid == st.st_uid ? 6 : a.in_group ? 3 : 0;
    allowed = ((st.st_mode >> shift) & 06) == 06;
  }
  if (!allowed) a.verdict = NodeAccess::Verdict::kDenied;
  return a;
}

std::string DescribeNodeProblem(const NodeAccess& a, const Credentials& who) {
  constexpr const char* kRule =
      "install the udev rule shipped with samara (it gives the ODrive, the CH9325 cable of the "
      "UT372, the GPD-3303S and USB serial adapters group dialout, mode 0660, and stable names "
      "under /dev/samara-*): sudo cp datasets/udev/99-samara.rules /etc/udev/rules.d/ && sudo "
      "udevadm control --reload-rules && sudo udevadm trigger, then replug";
  switch (a.verdict) {
    case NodeAccess::Verdict::kOk:
      return "";
    case NodeAccess::Verdict::kMissing:
      return fmt::format(
          "{} does not exist ({}): is the device plugged in and powered? "
          "ls -l /dev/serial/by-id/ lists serial devices; with the udev rule "
          "datasets/udev/99-samara.rules they also appear as /dev/samara-*",
          a.path, a.detail);
    case NodeAccess::Verdict::kNotADevice:
      return fmt::format(
          "{} is not a character device (mode {:o}): the rig file names the wrong path", a.path,
          a.mode);
    case NodeAccess::Verdict::kDenied:
      break;
  }
  const std::string node = fmt::format("{} is {}:{} mode {:04o}, not readable and writable by {}",
                                       a.path, a.owner, a.group, a.mode, who.name);
  if ((a.mode & 0060) == 0060 && !a.in_group) {
    return fmt::format("{}: add {} to group {} (sudo usermod -aG {} {}), then log in again", node,
                       who.name, a.group, a.group, who.name);
  }
  return fmt::format("{}: {}", node, kRule);
}

}  // namespace samara::io
