/* FiveBar plant model internals exposed for tests and benchmarks (the FMU itself only
 * exports fmi2* / fmi3*). The model registers itself as FMU_MODEL (fmu_model.h); its
 * equations are in fivebar_equations.h. */
#ifndef FIVEBAR_MODEL_H
#define FIVEBAR_MODEL_H

#include "fivebar_equations.h"

#endif
