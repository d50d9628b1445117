#include "skein/dds/paths.hpp"

#include <unistd.h>

namespace skein::dds {

std::filesystem::path executableDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::current_path(ec);
  return exe.parent_path();
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::string findDeployFile(const std::string& relative) {
  const std::filesystem::path candidates[] = {
      executableDir() / ".." / ".." / "deploy" / relative,
      std::filesystem::current_path() / "deploy" / relative};
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec))
      return std::filesystem::weakly_canonical(c, ec).string();
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw DdsError("cannot find deploy/" + relative + " (looked at " + tried + ")");
}

}  // namespace skein::dds
