"""The paper's published numbers (D'Avino et al., ../shared/paper.md), in one place: every report
that puts a result beside the paper takes them from here.

Section 7 gives them for its one production run (Figs. 20-22; 2000 time steps, phi in A = 0.277,
which it calls the 150-particle system):"""

#: mean area fraction in A of that run (Eq. 27), the phi at which eps_eff is quoted
PHI = 0.277
#: time averages of the bulk stress in A (Eq. 28; Fig. 20)
SIGMA_XX = 1.603
SIGMA_YY = -1.656
#: sigma_xy "fluctuates around a mean value that is very close to zero (about +-0.03-0.04)"
SIGMA_XY = 0.0
SIGMA_XY_FLUCTUATION = 0.03
#: the time-averaged effective elongation rate in A at PHI (below the imposed 0.5)
EPS_EFF = 0.485
#: closest-neighbour distances, horizontal / vertical (Fig. 21, the definition of its ref. [3])
D_H = 0.111
D_V = 0.106
