# herd::core: what every library shares: the error model (herd/core/error.h) and the one way a line reaches stderr
# (herd/core/printable.h: control characters and non-UTF-8 bytes escaped). Depends on nothing.
herd_add_library(core SOURCES printable.cc)
