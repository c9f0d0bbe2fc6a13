#!/bin/bash
# Reproduce every fixture (run from /work/fixtures/pyfr; see README.md)
set -e
. ./env.sh
python gen_meshes.py                       # tet/tet.msh pri/pri.msh hexseries/box3.msh curved/annulus.msh tet2/tet2.msh pri3/pri3.msh
(cd tet && pyfr import tet.msh tet.pyfrm && pyfr run -b opencl tet.pyfrm tet.ini)
(cd pri && pyfr import pri.msh pri.pyfrm && pyfr run -b opencl pri.pyfrm pri.ini)
(cd hexseries && pyfr import box3.msh box3.pyfrm && pyfr run -b opencl box3.pyfrm hex.ini)
(cd curved && pyfr import annulus.msh annulus.pyfrm && pyfr run -b opencl annulus.pyfrm curved.ini)
(cd tet2 && pyfr import tet2.msh tet2.pyfrm && pyfr run -b opencl tet2.pyfrm tet2.ini)
(cd pri3 && pyfr import pri3.msh pri3.pyfrm && pyfr run -b opencl pri3.pyfrm pri3.ini)
(cd tet && for s in tet-0.00 tet-0.10; do
    pyfr export volume tet.pyfrm $s.pyfrs $s.vtu -p double
    pyfr export volume tet.pyfrm $s.pyfrs $s.single.vtu -p single; done)
(cd pri && for s in pri-0.00 pri-0.10; do pyfr export volume pri.pyfrm $s.pyfrs $s.vtu -p double; done)
(cd hexseries && for s in hex-0.00 hex-0.10 hex-0.20 hex-0.30; do
    pyfr export volume box3.pyfrm $s.pyfrs $s.vtu -p double; done)
(cd curved && for s in curved-0.00 curved-0.02; do pyfr export volume annulus.pyfrm $s.pyfrs $s.vtu -p double; done)
(cd tet2 && pyfr export volume tet2.pyfrm tet2-0.05.pyfrs tet2-0.05.vtu -p double)   # last solution only
(cd pri3 && pyfr export volume pri3.pyfrm pri3-0.05.pyfrs pri3-0.05.vtu -p double)   # last solution only
python probes.py tet tet/tet.pyfrm tet/tet-0.10.pyfrs tet/tet.probes.csv
python probes.py pri pri/pri.pyfrm pri/pri-0.10.pyfrs pri/pri.probes.csv
python probes.py hexseries hexseries/box3.pyfrm hexseries/hex-0.30.pyfrs hexseries/hexseries.probes.csv
python probes.py curved curved/annulus.pyfrm curved/curved-0.02.pyfrs curved/curved.probes.csv
python probes.py tet2 tet2/tet2.pyfrm tet2/tet2-0.05.pyfrs tet2/tet2.probes.csv
python probes.py pri3 pri3/pri3.pyfrm pri3/pri3-0.05.pyfrs pri3/pri3.probes.csv
for c in tet:tet pri:pri hexseries:box3 curved:annulus tet2:tet2 pri3:pri3; do d=${c%%:*}; m=${c##*:}
    python h5dump.py $d/$m.pyfrm $(ls $d/*.pyfrs | tail -1) > $d/layout.txt
    for v in $d/*.vtu; do s=${v%.vtu}; s=${s%.single}; python vtucheck.py $d/$m.pyfrm $s.pyfrs $v; done
done
