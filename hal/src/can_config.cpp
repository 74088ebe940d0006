#include <fmt/format.h>

#include <camploc/hal/can_config.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/memory_bus.h>
#include <camploc/hal/socketcan_bus.h>

namespace camploc::hal {

std::string_view toString(CanTransport transport) {
    switch (transport) {
        case CanTransport::kSocketCan:
            return "socketcan";
        case CanTransport::kCandumpLog:
            return "candump";
        case CanTransport::kMemory:
            return "memory";
    }
    return "unknown";
}

CanConfig parseCanConfig(YamlMap map) {
    CanConfig config;
    config.transport = map.required("transport")
                           .asEnum<CanTransport>({{"socketcan", CanTransport::kSocketCan},
                                                  {"candump", CanTransport::kCandumpLog},
                                                  {"memory", CanTransport::kMemory}});
    if (auto v = map.optional("interface")) {
        config.interface = v->asNonEmptyString();
        if (config.interface.size() > 15 || config.interface.find(' ') != std::string::npos) {
            v->fail("an interface name of 1 to 15 characters without spaces");
        }
    }
    if (auto v = map.optional("fd")) {
        config.fd = v->asBool();
    }
    const std::filesystem::path base = std::filesystem::path(map.value().file()).parent_path();
    const auto resolve = [&base](const std::string& p) {
        const std::filesystem::path path(p);
        return path.is_absolute() || base.empty() ? path : base / path;
    };
    std::optional<YamlValue> log = map.optional("log");
    if (log) {
        YamlMap logMap = log->asMap();
        config.logOutput = resolve(logMap.required("output").asNonEmptyString());
        if (auto in = logMap.optional("input")) {
            if (config.transport != CanTransport::kCandumpLog) {
                in->failMessage("'log.input' applies only to transport 'candump'");
            }
            config.logInput = resolve(in->asNonEmptyString());
        }
        logMap.finish();
    } else if (config.transport == CanTransport::kCandumpLog) {
        map.value().failMessage("transport 'candump' needs 'log: {output: FILE}'");
    }
    if (auto v = map.optional("memory_tx_queue")) {
        config.memoryTxQueue = static_cast<std::size_t>(v->asInt(1, 100000));
    }
    map.finish();
    return config;
}

namespace {

Result<std::unique_ptr<CanBus>> openTransport(const CanConfig& config, const Clock& clock) {
    switch (config.transport) {
        case CanTransport::kSocketCan: {
            Result<std::unique_ptr<SocketCanBus>> bus =
                SocketCanBus::open(config.interface, config.fd);
            if (!bus) {
                return bus.error();
            }
            return std::unique_ptr<CanBus>(std::move(bus).value());
        }
        case CanTransport::kCandumpLog: {
            CandumpLogOptions options;
            options.interface = config.interface;
            options.outputPath = config.logOutput;
            options.inputPath = config.logInput;
            options.fd = config.fd;
            Result<std::unique_ptr<CandumpLogBus>> bus = CandumpLogBus::open(options, clock);
            if (!bus) {
                return bus.error();
            }
            return std::unique_ptr<CanBus>(std::move(bus).value());
        }
        case CanTransport::kMemory:
            return std::unique_ptr<CanBus>(
                std::make_unique<MemoryBus>(config.interface, config.memoryTxQueue, config.fd));
    }
    return fail(ErrorCode::kInternal, "unknown CAN transport");
}

}  // namespace

Result<std::unique_ptr<CanBus>> openCanBus(const CanConfig& config, const Clock& clock) {
    Result<std::unique_ptr<CanBus>> bus = openTransport(config, clock);
    if (!bus || config.transport == CanTransport::kCandumpLog || config.logOutput.empty()) {
        return bus;
    }
    // socketcan or memory with a log: a copy of what was sent, beside the bus.
    Result<LineAppender> file = LineAppender::open(config.logOutput, kNsPerSecond);
    if (!file) {
        return fail(ErrorCode::kIo,
                    fmt::format("cannot open CAN log for writing: {}", file.error().message));
    }
    return std::unique_ptr<CanBus>(std::make_unique<LoggedCanBus>(
        std::move(bus).value(),
        CandumpLogWriter(config.interface, std::move(file).value(), clock)));
}

}  // namespace camploc::hal
