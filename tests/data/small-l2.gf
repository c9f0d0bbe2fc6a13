FiniteElementSpace
FiniteElementCollection: L2_T1_3D_P1
VDim: 1
Ordering: 0

0.0
1.0
2.0
4.0
3.0
4.0
5.0
7.0
