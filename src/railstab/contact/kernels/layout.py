"""Index layout of the flat float64 arrays the contact kernels exchange.

All kernels share one signature style: C-contiguous float64 arrays whose slots
are named here, so that a time-step loop allocates them once and the kernels
compile to a single specialisation.

Surface vector (``surface.data`` of the object layer)
-----------------------------------------------------
``S_KIND`` surface kind (``KIND_*``), ``S_SIGN`` +1/-1 orientation of
``Γ,1 × Γ,2`` relative to the outward normal, ``S_U1MIN..S_U2MAX`` parameter
ranges, ``S_CONVEX`` (+1 convex, -1 concave, 0 mixed), ``S_NPIECES`` number of
profile pieces, ``S_SIZE`` characteristic length [m], ``S_PERIOD1/2`` period of
a periodic coordinate (0 = not periodic), data from ``S_DATA``.
"""

# --- surface kinds -------------------------------------------------------
KIND_REVOLUTION = 0        #: revolution of a planar profile about body y
KIND_EXTRUSION = 1         #: extrusion of a planar section along body x
KIND_SUPERELLIPSE_EXTRUSION = 2  #: extrusion of |y/a|^n + |z/b|^n = 1 along body x
KIND_SUPERELLIPSOID = 3    #: Barr super-ellipsoid (product of two super-ellipses)

# --- surface header -----------------------------------------------------
S_KIND = 0
S_SIGN = 1
S_U1MIN = 2
S_U1MAX = 3
S_U2MIN = 4
S_U2MAX = 5
S_CONVEX = 6
S_NPIECES = 7
S_SIZE = 8
S_PERIOD1 = 9
S_PERIOD2 = 10
S_DATA = 12

# --- planar curve pieces (rows of PIECE_WIDTH floats from S_DATA) ---------
PIECE_WIDTH = 12
PIECE_POLY = 0   #: [kind, t0, t1, a0, a1, a2, a3, b0, b1, b2, b3, -]; cubic in t - t0
PIECE_ARC = 1    #: [kind, t0, t1, ca, cb, R, alpha0, s, ...]; unit-speed circular arc

# --- options of the local solve -------------------------------------------
O_TOL = 0          #: convergence tolerance on the scaled step [m]
O_MAX_ITER = 1     #: maximum Newton iterations
O_TRUST = 2        #: trust radius of one Newton step [m]
O_BAND = 3         #: tolerance band on the parameter ranges [same unit as u]
O_NGRID = 4        #: samples per coordinate of the geometric first guess
O_WARM = 5         #: 1 = try the coordinates given as warm start first
O_FROZEN = 6       #: 4 slots (6..9): 1 = coordinate kept at its given value
O_PREDICT = 10     #: 1 = contact steps start from x extrapolated over the last committed steps
O_STAGE = 11       #: 0: that start from the warm x; c in (0, 1]: from the committed x, c of a step on
O_REACH = 12       #: r > 0: the solve ends (status REACHED) once a Newton iterate is within r [m] of a known
                   #: solution (O_REACH_POINT) and its Newton step is below r; 0: off
O_REACH_POINT = 13  #: 6 slots (13..18): that solution's points on A and on B, world [m]
OPTIONS_SIZE = 19

# --- geometric output of the local solve ----------------------------------
G_PA = 0           #: 3 slots: contact point on A, world [m]
G_PB = 3           #: 3 slots: contact point on B, world [m]
G_N = 6            #: 3 slots: unit contact normal, from B towards A
G_GAP = 9          #: signed normal gap (pA - pB)·n [m], < 0 penetrated
G_W = 10           #: W = ½|pA - pB|² [m²]
G_ITER = 11        #: Newton iterations used
G_NNEG = 12        #: number of negative eigenvalues of the (free) Hessian
G_RANGE = 13       #: 0 inside ranges, 1 inside the tolerance band, 2 outside
G_RESIDUAL = 14    #: max |g·t_i| over the unit tangents at the solution [m]
G_NFREE = 15       #: number of free convective coordinates
GEOM_SIZE = 16

# --- contact law parameters ------------------------------------------------
L_EPS_N = 0        #: normal penalty ε_N [N/m]
L_C_N = 1          #: normal damping c_N [N s/m]
L_EPS_T = 2        #: tangential penalty ε_T [N/m]
L_C_T = 3          #: tangential damping c_T [N s/m]
L_MU = 4           #: Coulomb friction coefficient μ [-]
L_NORMAL_LAW = 5   #: 0 linear penalty, 1 barrier (smooth, starts at gap L_BARRIER_GAP)
L_BARRIER_GAP = 6  #: barrier law: gap g_b at which the force starts [m]
L_BARRIER_EXP = 7  #: barrier law: exponent n of the polynomial part (>= 2)
L_BARRIER_FACTOR = 8  #: barrier law: the polynomial part spans factor·g_b < g <= g_b
L_TANGENT_GAP = 9  #: tangential gap update: TANGENT_TRAPEZOIDAL (default), TANGENT_END_TANGENT or TANGENT_CHORD
LAW_SIZE = 10

TANGENT_END_TANGENT = 0  #: previous material points to first order, tangents at the step end (first order in dt)
TANGENT_CHORD = 1        #: GIRAFFE's chord Γ_A(ζ_old) - Γ_B(θ_old) (as in the paper)
TANGENT_TRAPEZOIDAL = 2  #: the same with the tangents averaged over the step (second order in dt; default)
#: Names of the tangential-gap updates (``ContactLaw.tangential_gap``) and their codes.
TANGENTIAL_GAP_RULES = {"trapezoidal": TANGENT_TRAPEZOIDAL, "end_tangent": TANGENT_END_TANGENT,
                        "chord": TANGENT_CHORD}

NORMAL_LINEAR = 0
NORMAL_BARRIER = 1

# --- tangential history per contact pair -----------------------------------
H_VALID = 0        #: 1 = the pair was in contact at the last committed step
H_COORDS = 1       #: 4 slots: converged convective coordinates (ζ1, ζ2, θ1, θ2)
H_NORMAL = 5       #: 3 slots: normal at the last committed step
H_GT = 8           #: 3 slots: stored (elastic) tangential gap [m]
H_DISSIPATION = 11  #: cumulative frictional dissipation [J]
H_SLIP = 12        #: cumulative slip distance [m]
H_TANGENTS = 14    #: 12 slots: world tangents Γ_A,1, Γ_A,2, Γ_B,1, Γ_B,2 at the last step [m/unit]
H_STEP = 26        #: 4 slots: change of the coordinates over the last committed step (wrapped)
H_STEP_PREV = 30   #: 4 slots: the same over the step before
H_STEPS_VALID = 34  #: how many of H_STEP, H_STEP_PREV belong to consecutive steps in contact (0..2)
H_BRANCH = 35      #: 1 = the pair's branch is held over the step (railstab.dynamics.kernel.contact_wrench)
HISTORY_SIZE = 36

# --- output of a contact step (geometry + forces) --------------------------
F_GEOM = 0                 #: GEOM_SIZE slots: the geometry above
F_FORCE_A = GEOM_SIZE + 0  #: 3 slots: force on A [N]
F_MOMENT_A = GEOM_SIZE + 3  #: 3 slots: moment on A about A's reference point [N m]
F_FORCE_B = GEOM_SIZE + 6  #: 3 slots: force on B [N]
F_MOMENT_B = GEOM_SIZE + 9  #: 3 slots: moment on B about B's reference point [N m]
F_FN = GEOM_SIZE + 12      #: normal force magnitude (>= 0) [N]
F_FT = GEOM_SIZE + 13      #: 3 slots: tangential force on A [N]
F_GT = GEOM_SIZE + 16      #: 3 slots: tangential gap (trial) [m]
F_STICK = GEOM_SIZE + 19   #: 1 stick, 0 slip, -1 no tangential force
F_GN_RATE = GEOM_SIZE + 20  #: normal gap rate [m/s]
F_POINT = GEOM_SIZE + 21   #: 3 slots: force application point (pA + pB)/2 [m]
F_DISSIPATION = GEOM_SIZE + 24  #: frictional dissipation in this step [J]
OUT_SIZE = GEOM_SIZE + 26

# --- curvatures at the contact (kernels.curvature.relative_curvatures) -------
C_A = 0            #: Hertz relative curvature A (smaller) [1/m]
C_B = 1            #: Hertz relative curvature B (larger) [1/m]: gap ~ A x² + B y²
C_AXIS_A = 2       #: 3 slots: unit direction x of the A axis (tangent plane, world)
C_KAPPA_A = 5      #: 2 slots: principal curvatures of surface A, ascending [1/m]
C_KAPPA_B = 7      #: 2 slots: principal curvatures of surface B, ascending [1/m]
C_OMEGA = 9        #: angle between the first principal directions of A and B [rad]
CURVATURE_SIZE = 10

# --- status codes (int) -----------------------------------------------------
SEPARATED = 0              #: converged, surfaces apart (gap > 0)
PENETRATED = 1             #: converged, surfaces overlap (gap <= 0)
NOT_CONVERGED = 2          #: Newton did not converge within the iterations
OUT_OF_RANGE = 3           #: converged outside ranges + band: not a candidate
INTERSECTION = 4           #: stuck on the intersection curve (W ≈ 0): no penetrated point found
INVALID_INPUT = 5          #: NaN/inf in poses, coordinates or surfaces
NOT_A_CONTACT = 6          #: a stationary point, but normals not opposed
NORMAL_FLIPPED = 7         #: normal reversed with respect to the last step (cut the step)
REACHED = 8                #: an iterate reached the known solution of ``O_REACH``: not solved further

STATUS_NAMES = {
    SEPARATED: "separated",
    PENETRATED: "penetrated",
    NOT_CONVERGED: "not_converged",
    OUT_OF_RANGE: "out_of_range",
    INTERSECTION: "intersection",
    INVALID_INPUT: "invalid_input",
    NOT_A_CONTACT: "not_a_contact",
    NORMAL_FLIPPED: "normal_flipped",
    REACHED: "reached",
}
