/*
 * racs/racs.h - umbrella header: includes every public libracs module.
 * Include a single module header instead when you only need that module.
 */
#ifndef RACS_RACS_H
#define RACS_RACS_H

#include "racs/common.h"
#include "racs/link.h"
#include "racs/peak_fixed.h"
#include "racs/peak.h"
#include "racs/peak_synth.h"
#include "racs/camera.h"
#include "racs/triangulate.h"
#include "racs/resolution.h"
#include "racs/calib.h"
#include "racs/grid.h"
#include "racs/gridio.h"
#include "racs/plyio.h"
#include "racs/pack.h"
#include "racs/pack_sim.h"

#endif /* RACS_RACS_H */
