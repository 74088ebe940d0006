map: m
loop: {rate_hz: 30}
log: {level: debug, categories: {can: error}}
