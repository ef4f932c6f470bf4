// Validate-then-push of a parameter set (see push_file.h).
#include "deploy/push_file.h"

namespace ankletune::deploy {

PushResult PushParameterSet(const ParameterSet& set, const std::string& where,
                            CanTransport* transport, CanHostOptions options) {
  ValidateParameterSet(set, where);
  const controllers::ParameterBlock block = CanonicalBlock(set.block);
  options.firmware_min = set.firmware_min;
  options.firmware_max = set.firmware_max;
  CanHost host(transport, options);
  return host.Push(BlockBytes(block), block.schema_version, block.generation);
}

PushResult PushParameterFile(const std::filesystem::path& path, CanTransport* transport,
                             const CanHostOptions& options) {
  const ParameterSet set = ReadParameterSet(path);
  return PushParameterSet(set, path.string(), transport, options);
}

}  // namespace ankletune::deploy
