// A rigid strip footing of width B = 1 on a granular layer of depth 1 over an elastic
// bedrock of depth 1, the half right of the axis of symmetry (x = 0): [0, 2.5] x [0, 2],
// the rock below y = 1, the footing on the top from x = 0 to b = 0.5. Q8 elements, finer
// towards the footing's edge and the surface, in four transfinite blocks.
// Make it (gmsh 4.8.4, Debian 12):
//   gmsh -2 -format msh41 footing_on_rock.geo -o footing_on_rock.msh
// Groups: axis (x = 0), side (x = 2.5), base (y = 0), footing (y = 2, x <= b),
// surface (y = 2, x >= b); regions "sand" (y > 1) and "rock" (y < 1).
If (!Exists(b)) b = 0.5; EndIf
If (!Exists(W)) W = 2.5; EndIf
If (!Exists(DR)) DR = 1.0; EndIf // depth of the rock
If (!Exists(D)) D = 2.0; EndIf   // of rock and sand together
If (!Exists(NF)) NF = 3; EndIf   // elements under the footing
If (!Exists(NS)) NS = 4; EndIf   // elements beside it
If (!Exists(NR)) NR = 2; EndIf   // elements over the rock's depth
If (!Exists(NL)) NL = 3; EndIf   // elements over the sand's depth
If (!Exists(GS)) GS = 1.4; EndIf // growth of the elements away from the footing's edge
If (!Exists(GD)) GD = 1.3; EndIf // growth of the sand's elements downwards
Point(1) = {0, 0, 0};
Point(2) = {b, 0, 0};
Point(3) = {W, 0, 0};
Point(4) = {W, DR, 0};
Point(5) = {b, DR, 0};
Point(6) = {0, DR, 0};
Point(7) = {W, D, 0};
Point(8) = {b, D, 0};
Point(9) = {0, D, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5};
Line(8) = {4, 7};
Line(9) = {7, 8};
Line(10) = {8, 9};
Line(11) = {9, 6};
Line(12) = {5, 8};
Curve Loop(1) = {1, 7, 5, 6};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(2) = {2};
Curve Loop(3) = {-5, 12, 10, 11};
Plane Surface(3) = {3};
Curve Loop(4) = {-4, 8, 9, -12};
Plane Surface(4) = {4};
Transfinite Curve{1, 5, 10} = NF + 1;
// Beside the footing the elements grow away from its edge (x = b) by GS each.
Transfinite Curve{2} = NS + 1 Using Progression GS;
Transfinite Curve{4, 9} = NS + 1 Using Progression 1 / GS;
Transfinite Curve{3, 6, 7} = NR + 1;
// In the sand they grow downwards from the surface by GD each (curves 8 and 12 run
// upwards, curve 11 downwards).
Transfinite Curve{8, 12} = NL + 1 Using Progression 1 / GD;
Transfinite Curve{11} = NL + 1 Using Progression GD;
Transfinite Surface{1} = {1, 2, 5, 6};
Transfinite Surface{2} = {2, 3, 4, 5};
Transfinite Surface{3} = {6, 5, 8, 9};
Transfinite Surface{4} = {5, 4, 7, 8};
Recombine Surface{1, 2, 3, 4};
Physical Curve("base") = {1, 2};
Physical Curve("side") = {3, 8};
Physical Curve("surface") = {9};
Physical Curve("footing") = {10};
Physical Curve("axis") = {6, 11};
Physical Surface("rock") = {1, 2};
Physical Surface("sand") = {3, 4};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
