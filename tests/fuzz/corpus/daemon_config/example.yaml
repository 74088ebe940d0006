# camplocd configuration. Every key is checked at start-up: a misspelt or
# unknown key, or a value out of range, stops the daemon with a message that
# names this file, the line and the key.

log:
  # debug | info | notice | warning | error
  level: info
  # Per-component overrides, by log category.
  categories:
    daemon: info

loop:
  # Fixed loop rate in Hz, 1 to 30.
  rate_hz: 10

# The site map built by `camploc map build`. A relative path is relative to
# this file.
map: /var/lib/camploc/site.map
