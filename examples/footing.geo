// A rigid strip footing of width B = 1 on a layer of depth 2, the half right of the axis
// of symmetry (x = 0): [0, 2.5] x [0, 2], the footing on the top from x = 0 to b = 0.5.
// Q8 elements, finer towards the footing's edge, in two transfinite blocks.
// Make it (gmsh 4.8.4, Debian 12):
//   gmsh -2 -format msh41 footing.geo -o footing.msh
// Groups: axis (x = 0), side (x = 2.5), base (y = 0), footing (y = 2, x <= b),
// surface (y = 2, x >= b); the domain is "soil".
// Each size may be set from the command line (gmsh -setnumber W 10 ...): a larger, finer
// variant is the reference of docs/problems.md.
If (!Exists(b)) b = 0.5; EndIf
If (!Exists(W)) W = 2.5; EndIf
If (!Exists(D)) D = 2.0; EndIf
If (!Exists(NF)) NF = 3; EndIf // elements under the footing
If (!Exists(NS)) NS = 4; EndIf // elements beside it
If (!Exists(ND)) ND = 4; EndIf // elements over the depth
If (!Exists(GS)) GS = 1.4; EndIf // growth of the elements away from the footing's edge
If (!Exists(GD)) GD = 1.3; EndIf // growth of the elements downwards
Point(1) = {0, 0, 0};
Point(2) = {b, 0, 0};
Point(3) = {W, 0, 0};
Point(4) = {W, D, 0};
Point(5) = {b, D, 0};
Point(6) = {0, D, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5};
Curve Loop(1) = {1, 7, 5, 6};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(2) = {2};
Transfinite Curve{1, 5} = NF + 1;
// Beside the footing the elements grow away from its edge (x = b) by GS each.
Transfinite Curve{2} = NS + 1 Using Progression GS;
Transfinite Curve{4} = NS + 1 Using Progression 1 / GS;
// Over the depth they grow downwards from the surface by GD each.
// (curves 3 and 7 run upwards, curve 6 downwards)
Transfinite Curve{3, 7} = ND + 1 Using Progression 1 / GD;
Transfinite Curve{6} = ND + 1 Using Progression GD;
Transfinite Surface{1} = {1, 2, 5, 6};
Transfinite Surface{2} = {2, 3, 4, 5};
Recombine Surface{1, 2};
Physical Curve("base") = {1, 2};
Physical Curve("side") = {3};
Physical Curve("surface") = {4};
Physical Curve("footing") = {5};
Physical Curve("axis") = {6};
Physical Surface("soil") = {1, 2};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
