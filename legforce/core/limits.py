"""Limits on what a description may hold: sizes (so that every load and analysis ends in bounded
time and memory) and physical ranges (so that every number is finite and far from overflow); and
the ranges of an analysis's own inputs that the command line gives (a load, terrain springs, an
overturning swing; the other bounds of the command line are in :mod:`legforce.cli.numbers`).

Every limit is checked once, at load, and a description outside it is refused with a
:class:`~legforce.core.errors.DescriptionError` naming the key. The README's "Descriptions" section
lists them; the timings quoted below were measured on the 2-core development machine (shared,
so loaded) with ``legforce solve ... --json`` (commands in the README).
"""

from __future__ import annotations

# -- the description file itself -----------------------------------------------------------------
#: Largest description file (robot, terrain, sidecar) [bytes]. The shipped files are below 9 kB
#: and a 12-module robot written out in full (no YAML aliases) is 35 kB; the pure-Python YAML
#: parser read about 57 kB/s on the loaded machine (a 100-module robot, 291 kB: 5.1 s), so this
#: bounds parsing to about 4.5 s.
DESCRIPTION_MAX_BYTES = 262_144
#: Deepest nesting of mappings and lists in a description [levels]. The shipped files nest at
#: most 6 levels; the YAML composer and pydantic recurse once per level (Python's recursion
#: limit is 1000 frames).
YAML_MAX_DEPTH = 32
#: Most values (mappings, lists and scalars, YAML aliases counted once per use) in a description.
#: A 12-module robot holds about 4,900; the bound stops alias "bombs" that expand exponentially.
YAML_MAX_NODES = 200_000
#: Longest name (robot, module, leg, joint, foot, frame, terrain) [characters].
NAME_MAX_CHARS = 200

# -- robot size ----------------------------------------------------------------------------------
#: Most modules of a modular robot. Pinocchio's Data grows as joints x dofs^2 (measured: about
#: 0.1 s and 20 MB per createData at 10 modules, 0.75 s at 20, out of memory at 100), and an
#: analysis creates several. Measured ``solve`` on flat ground: 12 modules 2.8 s and 280 MB,
#: 16 modules 6.3 s and 460 MB, 20 modules 9.8 s and 750 MB; 12 keeps it within about 3 s.
MODULAR_MAX_MODULES = 12
#: Most actuated joints of any robot (URDF robots too): those of a 12-module robot, 9 * 12 - 3.
ROBOT_MAX_JOINTS = 105
#: Largest URDF file [bytes] (the shipped minipod is 6 kB).
URDF_MAX_BYTES = 10_485_760

# -- physical ranges (SI units) ------------------------------------------------------------------
#: Largest mass of one body or of one design variable [kg] (the heaviest walking machines weigh
#: a few 10^4 kg).
MASS_MAX_KG = 1e6
#: Largest |coordinate| or length of a robot (link lengths, offsets, centres of mass, mounts,
#: foot points, platform sizes) [m].
ROBOT_LENGTH_MAX_M = 1e3
#: Largest |component| of an inertia tensor [kg m^2]: MASS_MAX_KG x (ROBOT_LENGTH_MAX_M)^2.
INERTIA_MAX_KG_M2 = 1e12
#: Largest |angle| [in the file's angle unit: two turns in degrees, generous in radians].
ANGLE_MAX = 720.0
#: Largest Young's or shear modulus [Pa] (diamond: 1.2e12 Pa).
MODULUS_MAX_PA = 1e13
#: Largest second moment of area or torsion constant [m^4] and cross-section area [m^2].
SECTION_MAX = 1.0
#: Smallest and largest stiffness of a leg segment or joint spring, in SI units (EI_y, EI_z,
#: GI_x [N m^2], EA [N], rotational springs [N m/rad]), whether given directly or as E x I.
#: 1e-6 N m^2 is the bending stiffness of a 0.1 mm steel wire; with lengths up to 1e3 m the
#: compliances L^3 / EI stay below 1e15 and finite.
STIFFNESS_MIN = 1e-6
STIFFNESS_MAX = 1e13
#: Largest joint torque limit [N m].
EFFORT_MAX_NM = 1e8
#: Largest Coulomb friction coefficient [-] (rubber on clean glass is about 2-4).
MU_MAX = 10.0
#: Smallest and largest magnitude of the gravity vector [m/s^2] (Ceres 0.28, the Sun 274).
GRAVITY_MIN_MPS2 = 1e-3
GRAVITY_MAX_MPS2 = 1e3

# -- an analysis's inputs (the command line's --load, --terrain-stiffness, overturn) ------------
#: Largest |component| of an external force [N]: the weight of MASS_MAX_KG on Earth (9.8e6 N).
#: The forces, moments (with points within TERRAIN_EXTENT_MAX_M) and their squares in the QPs
#: stay below 1e30, far from overflow.
LOAD_MAX_N = 1e7
#: Smallest and largest terrain spring stiffness at a contact [N/m]: 1e3 N/m is a foot sinking
#: 1 cm under 10 N (soft mud, snow); 1e12 N/m is stiffer than a steel contact (Hertz, a 1 cm
#: steel sphere on steel at 1 kN: about 1e8 N/m); the compliances 1/k then stay within the leg
#: segments' (1e-15 .. 1e15).
TERRAIN_STIFFNESS_MIN_N_M = 1e3
TERRAIN_STIFFNESS_MAX_N_M = 1e12
#: Longest swing of the overturning analysis (step length / speed) [s]: a slow walking robot
#: swings a leg in a few seconds; the motion is integrated over 10 swings (DOP853, rtol 1e-12),
#: which took 3 s for a 10 s swing and 76 s for a 1000 s one.
OVERTURN_SWING_MAX_S = 10.0
#: Largest displacement of a foothold (the elastic methods' foothold errors) [m]: the linear
#: (small-displacement) model; a foot 5 cm off its foothold stands in another stance.
FOOTHOLD_ERROR_MAX_M = 0.05

# -- terrain size and ranges ---------------------------------------------------------------------
#: Largest |coordinate| of a terrain (domains, origins, offsets, friction regions, mesh vertices,
#: height-map extents and heights) [m].
TERRAIN_EXTENT_MAX_M = 1e4
#: Largest |user parameter| of a terrain expression [-].
EXPRESSION_PARAM_MAX = 1e6
#: Most risers of a stair. A closest-point query tests every step: measured about 22 us per
#: step per query (1000 steps: 22 ms a query, 10,000 steps: 0.23 s), so 100 steps keep a query
#: near 2 ms; building codes limit a flight to about 16-18 risers.
STAIRS_MAX_STEPS = 100
#: Most cells of a height map. Measured (load, then place + solve of the hexapod on a rough
#: grid): 1000 x 1000 CSV 1.1 s + 2.8 s, 2000 x 2000 CSV 3.6 s + 21 s and 500 MB.
HEIGHTMAP_MAX_CELLS = 1_000_000
#: Largest height-map file [bytes] (64 bytes a cell at the largest grid).
HEIGHTMAP_MAX_BYTES = 67_108_864
#: Most triangles of a terrain mesh. Measured load: 320,000 faces 3.0 s and 430 MB,
#: 980,000 faces 10.9 s and 900 MB; queries stay under a millisecond (k-d tree).
MESH_MAX_FACES = 250_000
#: Largest mesh file [bytes] (an ASCII STL takes about 250 bytes a face).
MESH_MAX_BYTES = 67_108_864
#: Smallest and largest mesh scale factor and height-map z_scale magnitude [-].
SCALE_MIN = 1e-6
SCALE_MAX = 1e6

# -- terrain expressions -------------------------------------------------------------------------
#: Deepest nesting of a terrain expression's syntax tree [levels] (``sin(sin(...))``, long sums;
#: the tree is built recursively).
EXPRESSION_MAX_DEPTH = 100
#: Most syntax-tree nodes of a terrain expression (a 40-term polynomial has about 250).
EXPRESSION_MAX_NODES = 600
#: Most nodes of the sympy tree of any first derivative (checked before the second derivatives
#: are taken: a product of 13 sines reaches it).
EXPRESSION_MAX_GRADIENT_NODES = 1000
#: Most nodes of the sympy tree of any first or second derivative. The cost of differentiating
#: and compiling grows with it: a product of 10 sines (gradient 600, Hessian entries 2,800 nodes)
#: takes about 2-4 s, of 20 sines 15 s, of 59 sines more than minutes.
EXPRESSION_MAX_DERIVATIVE_NODES = 3000
