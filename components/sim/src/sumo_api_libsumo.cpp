// The libsumo backend: SUMO runs inside this process (one simulation per process).
#include <libsumo/libsumo.h>
#define IAHRL_SUMO_NS libsumo
#define IAHRL_SUMO_BACKEND "libsumo"
#include "sumo_api_impl.inc"
