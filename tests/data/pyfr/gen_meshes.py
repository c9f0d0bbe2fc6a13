# Gmsh Python-API scripts for the PyFR fixture meshes (Gmsh 4.15, MSH 4.1 ASCII)
import math, sys
import gmsh

PI = math.pi
L = 2*PI

def start(name):
    gmsh.initialize()
    gmsh.option.setNumber('General.Terminal', 0)
    gmsh.option.setNumber('Mesh.MshFileVersion', 4.1)
    gmsh.option.setNumber('Mesh.Binary', 0)
    gmsh.model.add(name)

def periodic_box_names(vol):
    """Tag the 6 faces of an OCC box [-pi,pi]^3 periodic_<k>_l/r, volume fluid."""
    occ = gmsh.model.occ
    faces = gmsh.model.getBoundary([(3, vol)], oriented=False)
    eps = 1e-6
    byaxis = {}
    for d, s in faces:
        c = occ.getCenterOfMass(2, s)
        for k in range(3):
            if abs(c[k] + PI) < eps: byaxis[(k, 'l')] = s
            if abs(c[k] - PI) < eps: byaxis[(k, 'r')] = s
    for k in range(3):
        l, r = byaxis[(k, 'l')], byaxis[(k, 'r')]
        T = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        T[4*k + 3] = L
        gmsh.model.mesh.setPeriodic(2, [r], [l], T)
    for k in range(3):
        for side in 'lr':
            gmsh.model.addPhysicalGroup(2, [byaxis[(k, side)]],
                                        name=f'periodic_{k}_{side}')
    gmsh.model.addPhysicalGroup(3, [vol], name='fluid')

def tet(out='tet/tet.msh'):
    start('tet')
    occ = gmsh.model.occ
    v = occ.addBox(-PI, -PI, -PI, L, L, L)
    occ.synchronize()
    periodic_box_names(v)
    # structured 2x2x2 transfinite box, not recombined -> Gmsh splits each
    # cell into 6 tetrahedra (48 tets)
    for d, cc in gmsh.model.getEntities(1):
        gmsh.model.mesh.setTransfiniteCurve(cc, 3)
    for d, ss in gmsh.model.getEntities(2):
        gmsh.model.mesh.setTransfiniteSurface(ss)
    gmsh.model.mesh.setTransfiniteVolume(v)
    gmsh.model.mesh.generate(3)
    gmsh.write(out)
    gmsh.finalize()

def pri(out='pri/pri.msh'):
    # Triangles in the xy plane extruded in z with recombined layers -> prisms
    start('pri')
    geo = gmsh.model.geo
    lc = PI
    p = [geo.addPoint(x, y, -PI, lc) for x, y in
         [(-PI, -PI), (PI, -PI), (PI, PI), (-PI, PI)]]
    c = [geo.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]
    loop = geo.addCurveLoop(c)
    s = geo.addPlaneSurface([loop])
    ext = geo.extrude([(2, s)], 0, 0, L, numElements=[2], recombine=True)
    geo.synchronize()
    # ext: [top surface, volume, lateral surfaces for c[0..3]]
    top, vol = ext[0][1], ext[1][1]
    lat = [e[1] for e in ext[2:6]]
    # lateral surfaces: lat[0] y=-pi, lat[1] x=+pi, lat[2] y=+pi, lat[3] x=-pi
    # make curve meshes match so lateral faces match
    gmsh.model.mesh.setPeriodic(1, [c[1]], [c[3]],
        [1, 0, 0, L, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    gmsh.model.mesh.setPeriodic(1, [c[2]], [c[0]],
        [1, 0, 0, 0, 0, 1, 0, L, 0, 0, 1, 0, 0, 0, 0, 1])
    gmsh.model.addPhysicalGroup(2, [lat[3]], name='periodic_0_l')
    gmsh.model.addPhysicalGroup(2, [lat[1]], name='periodic_0_r')
    gmsh.model.addPhysicalGroup(2, [lat[0]], name='periodic_1_l')
    gmsh.model.addPhysicalGroup(2, [lat[2]], name='periodic_1_r')
    gmsh.model.addPhysicalGroup(2, [s], name='periodic_2_l')
    gmsh.model.addPhysicalGroup(2, [top], name='periodic_2_r')
    gmsh.model.addPhysicalGroup(3, [vol], name='fluid')
    gmsh.model.mesh.generate(3)
    gmsh.write(out)
    gmsh.finalize()

def hexbox():
    start('hex')
    occ = gmsh.model.occ
    v = occ.addBox(-PI, -PI, -PI, L, L, L)
    occ.synchronize()
    periodic_box_names(v)
    n = 3
    for d, cc in gmsh.model.getEntities(1):
        gmsh.model.mesh.setTransfiniteCurve(cc, n + 1)
    for d, ss in gmsh.model.getEntities(2):
        gmsh.model.mesh.setTransfiniteSurface(ss)
        gmsh.model.mesh.setRecombine(2, ss)
    gmsh.model.mesh.setTransfiniteVolume(v)
    gmsh.model.mesh.generate(3)
    gmsh.write('hexseries/box3.msh')
    gmsh.finalize()

def curved():
    # Quarter annulus r in [1,2], theta in [0,pi/2], z in [0,1]; 2x3x2 hexes,
    # second order (27-node) elements with nodes on the true circular arcs
    start('curved')
    geo = gmsh.model.geo
    o = geo.addPoint(0, 0, 0)
    a1 = geo.addPoint(1, 0, 0); a2 = geo.addPoint(2, 0, 0)
    b1 = geo.addPoint(0, 1, 0); b2 = geo.addPoint(0, 2, 0)
    l1 = geo.addLine(a1, a2)
    arc2 = geo.addCircleArc(a2, o, b2)
    l2 = geo.addLine(b2, b1)
    arc1 = geo.addCircleArc(b1, o, a1)
    loop = geo.addCurveLoop([l1, arc2, l2, arc1])
    s = geo.addPlaneSurface([loop])
    geo.mesh.setTransfiniteCurve(l1, 3)
    geo.mesh.setTransfiniteCurve(l2, 3)
    geo.mesh.setTransfiniteCurve(arc1, 4)
    geo.mesh.setTransfiniteCurve(arc2, 4)
    geo.mesh.setTransfiniteSurface(s)
    geo.mesh.setRecombine(2, s)
    ext = geo.extrude([(2, s)], 0, 0, 1, numElements=[2], recombine=True)
    geo.synchronize()
    top, vol = ext[0][1], ext[1][1]
    lat = [e[1] for e in ext[2:6]]
    gmsh.model.addPhysicalGroup(2, [s, top] + lat, name='wall')
    gmsh.model.addPhysicalGroup(3, [vol], name='fluid')
    gmsh.option.setNumber('Mesh.ElementOrder', 2)
    gmsh.option.setNumber('Mesh.SecondOrderLinear', 0)
    gmsh.option.setNumber('Mesh.SecondOrderIncomplete', 0)
    gmsh.model.mesh.generate(3)
    gmsh.write('curved/annulus.msh')
    gmsh.finalize()

def tet2():
    # same 48-tet periodic box as tet(), for the order-2 case
    tet('tet2/tet2.msh')

def pri3():
    # same 28-prism mesh as pri(), for the order-3 case
    pri('pri3/pri3.msh')

for f in sys.argv[1:] or ['tet', 'pri', 'hexbox', 'curved', 'tet2', 'pri3']:
    globals()[f]()
