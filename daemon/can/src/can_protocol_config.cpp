#include <camploc/can/can_protocol_config.h>

namespace camploc::can {

ProtocolConfig parseProtocolConfig(YamlMap map) {
    ProtocolConfig c;
    if (auto v = map.optional("source_address")) {
        c.sourceAddress = static_cast<std::uint8_t>(v->asInt(0, 253));
    }
    if (auto v = map.optional("controller_address")) {
        c.controllerAddress = static_cast<std::uint8_t>(v->asInt(0, 255));
        if (c.controllerAddress == 254) {
            v->fail("an address in [0, 253], or 255 for any");
        }
    }
    if (auto v = map.optional("priority_pose")) {
        c.priorityPose = static_cast<std::uint8_t>(v->asInt(0, 7));
    }
    if (auto v = map.optional("priority_safety")) {
        c.prioritySafety = static_cast<std::uint8_t>(v->asInt(0, 7));
    }
    if (auto v = map.optional("priority_health")) {
        c.priorityHealth = static_cast<std::uint8_t>(v->asInt(0, 7));
    }
    map.finish();
    if (c.controllerAddress == c.sourceAddress) {
        map.value().failMessage("controller_address must differ from source_address");
    }
    return c;
}

}  // namespace camploc::can
