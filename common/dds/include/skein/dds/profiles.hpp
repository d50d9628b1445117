#pragma once
// The Fast DDS XML profile files: loading them (each once per process), checking that they
// define every profile Skein uses, and the emulated communication model read from the --qos file.
#include <string>

#include <fastdds/rtps/attributes/PropertyPolicy.h>

#include "skein/dds/error.hpp"
#include "skein/controller/neighbour.hpp"

namespace skein::dds {

// Loads a Fast DDS XML profile file. `option` names where it came from in errors ("--dds").
// Throws DdsError naming the file when it is missing or Fast DDS rejects it.
void loadProfileFile(const std::string& path, const std::string& option);

// Forgets every loaded profile (Fast DDS's and the record of files loaded once), so that a file
// of the same path or profile names can be loaded again: for a process that reads many profile
// files one after the other (the fuzzers), never while a participant is alive.
void forgetProfileFiles();

// The endpoint profiles every communication model shares: endpoints.xml beside `qos_file` (so a
// folder of models carries its own), else deploy/qos/endpoints.xml (findDeployFile).
std::string endpointsFileFor(const std::string& qos_file);
// Loads endpointsFileFor(qos_file) and then the communication model `qos_file` (--qos), each once.
void loadQosFiles(const std::string& qos_file);
// Checks that the loaded files define every writer/reader profile Skein uses and the model.
void checkQosProfiles(const std::string& qos_file);
// Checks the loaded endpoint profiles of `endpoints` (checkQosProfiles' first part).
void checkEndpointProfiles(const std::string& endpoints);
// No --qos: the model is the scenario's (the Mission's); loads and checks deploy's endpoints.xml.
void loadEndpointsOnly();

// The emulated communication model from the skein.delay.* properties (topics.hpp). `source`
// names the file in errors. min_steps and max_steps are required, drop_probability (0) and seed
// (1) optional; integers 0 <= min <= max <= 20, drop_probability in [0, 1].
DelayModelParams delayModelFromProperties(const eprosima::fastrtps::rtps::PropertyPolicy& props,
                                          const std::string& source);
// Loads the QoS files (once) and reads the delay_model profile of `qos_file`, after checking
// that the shared plan_reader profile is RELIABLE with a KEEP_LAST depth of at least
// max_steps + 2. Every program reads the model this way, so they cannot disagree.
DelayModelParams delayModelFromQosFile(const std::string& qos_file);
// "paper_delay" for ".../paper_delay.xml": the summary's qos_profile.
std::string profileName(const std::string& qos_file);

}  // namespace skein::dds
