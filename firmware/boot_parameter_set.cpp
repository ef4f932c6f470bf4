// The exported C header, included at file scope (it is plain C: no
// namespace of its own), checked against this build's parameter block.
#include "firmware/boot_parameter_set.h"

#include "ankletune_boot_parameter_set.h"
#include "controllers/parameter_block.h"

static_assert(ANKLETUNE_PARAMETER_SET_SCHEMA_VERSION == ankletune::controllers::kParameterSchemaVersion,
              "the compiled-in parameter set was exported for another parameter schema");
static_assert(ANKLETUNE_PARAMETER_SET_IMAGE_BYTES == sizeof(ankletune::controllers::ParameterBlock),
              "the compiled-in parameter set has another block size");

namespace ankletune::firmware {

const uint8_t* BootImage() { return kImage; }
uint32_t BootImageSize() { return sizeof kImage; }
uint32_t BootGeneration() { return kGeneration; }

}  // namespace ankletune::firmware
