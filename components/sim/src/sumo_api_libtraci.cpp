// The libtraci backend: a TraCI socket to a `sumo` or `sumo-gui` process.
#include <libsumo/libtraci.h>
#define IAHRL_SUMO_NS libtraci
#define IAHRL_SUMO_BACKEND "libtraci"
#include "sumo_api_impl.inc"
