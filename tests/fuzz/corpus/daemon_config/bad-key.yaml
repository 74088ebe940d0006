# A configuration with a misspelt key: loop.rate instead of loop.rate_hz.
log:
  level: info
loop:
  rate: 10
map: site.map
