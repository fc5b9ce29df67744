/* The library's own plant model stepped for the C tests and the step benchmark: RK4 on the full
 * coordinates (p, pd) at h / 10 under the torque tau (the forward dynamics of the controller's
 * model, so the plant and the model agree exactly unless a test makes them differ). */
#ifndef CONTROLLER_PLANT_RK4_H
#define CONTROLLER_PLANT_RK4_H

#include "fivebar_controller.h"

static inline void plant_step(const fb_params *par, double p[4], double pd[4], const double tau[2],
                              double h)
{
    for (int s = 0; s < 10; s++) {
        double k[4][8], x[8], a[4];
        const double dt = h / 10;
        for (int st = 0; st < 4; st++) {
            const double c = st == 0 ? 0 : (st == 3 ? 1 : 0.5);
            for (int i = 0; i < 8; i++)
                x[i] = (i < 4 ? p[i] : pd[i - 4]) + (st ? c * dt * k[st - 1][i] : 0.0);
            fbc_forward_dynamics(par, x, x + 4, tau, a, NULL);
            for (int i = 0; i < 4; i++) { k[st][i] = x[4 + i]; k[st][4 + i] = a[i]; }
        }
        for (int i = 0; i < 4; i++) {
            p[i] += dt / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
            pd[i] += dt / 6 * (k[0][4 + i] + 2 * k[1][4 + i] + 2 * k[2][4 + i] + k[3][4 + i]);
        }
    }
}

#endif
