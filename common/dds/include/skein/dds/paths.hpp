#pragma once
// Where a program finds its default files (deploy/) and what it calls this machine.
#include <filesystem>
#include <string>

#include "skein/dds/error.hpp"

namespace skein::dds {

// deploy/<relative> of the executable's repository (<exe dir>/../../deploy, the build tree
// layout build/bin/), else of the current directory. Throws DdsError saying where it looked.
std::string findDeployFile(const std::string& relative);
std::filesystem::path executableDir();
// This machine's name (gethostname), "?" when it has none: the AgentStatus host, mission ids.
std::string hostName();

}  // namespace skein::dds
