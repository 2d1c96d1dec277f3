# herd::core: what every library shares: the error model (herd/core/error.h). Header-only, depends on nothing.
herd_add_library(core)
