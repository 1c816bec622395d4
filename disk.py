import numpy as np, anigeo, warnings
from anigeo import Domain, Metric
for tol in ("auto", 1.0):
    r = []
    for k in (1, 3):
        n = 81*k; ii, jj = np.mgrid[0:n, 0:n]
        disk = (ii - n/2) ** 2 + (jj - n/2) ** 2 <= (35.0*k) ** 2
        met = Metric.constant(np.diag([1/(3.0*k)**2, 1/(24.0*k)**2]), (n, n))
        m = anigeo.mesh(met, Domain.from_mask(disk), size='unit', boundary_tol=tol)
        lp = m.boundary_loops[0]; a, b = m.points[lp], m.points[np.roll(lp, -1)]
        sag = 35.0*k - np.hypot(*(0.5*(a+b) - n/2).T)
        r.append((len(lp), m.n_triangles, round(sag.max()/k, 2)))
    print(tol, r)
