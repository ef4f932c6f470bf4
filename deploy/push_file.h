// A parameter set pushed to a device as one transaction: the file is read
// and checked by the device's own validator first, so a damaged, truncated,
// out-of-range or wrong-schema file is refused (InputError with the reason)
// before a single frame is sent; then deploy::CanHost pushes the block.
#pragma once

#include <filesystem>

#include "deploy/can_host.h"
#include "deploy/parameter_set.h"

namespace ankletune::deploy {

// Validates (throws InputError naming `where`), then pushes set.block with
// the set's firmware range in the envelope.
PushResult PushParameterSet(const ParameterSet& set, const std::string& where,
                            CanTransport* transport, CanHostOptions options);
PushResult PushParameterFile(const std::filesystem::path& path, CanTransport* transport,
                             const CanHostOptions& options);

}  // namespace ankletune::deploy
