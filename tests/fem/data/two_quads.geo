// Two Q8 elements on [0,2]x[0,1], for the reader tests. Remake with
//   gmsh -2 -format msh41 two_quads.geo -o two_quads_v41.msh
//   gmsh -2 -format msh22 two_quads.geo -o two_quads_v22.msh
Point(1) = {0, 0, 0, 1};
Point(2) = {2, 0, 0, 1};
Point(3) = {2, 1, 0, 1};
Point(4) = {0, 1, 0, 1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 3;
Transfinite Curve{2, 4} = 2;
Transfinite Surface{1};
Recombine Surface{1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
Physical Surface("domain") = {1};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
