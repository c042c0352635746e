/*
 * racs/racs.h - umbrella header: includes every public libracs module.
 * Include a single module header instead when you only need that module.
 */
#ifndef RACS_RACS_H
#define RACS_RACS_H

#include "racs/common.h"
#include "racs/pack.h"
#include "racs/pack_sim.h"

#endif /* RACS_RACS_H */
