// The protocol settings (addresses, priorities) from the configuration's
// `can.protocol` section; kept apart from the codec so the codec needs no YAML.
#pragma once

#include <camploc/can/can_protocol.h>
#include <camploc/core/yaml.h>

namespace camploc::can {

/// Reads a `protocol:` map: source_address, controller_address, priority_pose,
/// priority_safety, priority_health (all optional). Throws ConfigError.
ProtocolConfig parseProtocolConfig(YamlMap map);

}  // namespace camploc::can
