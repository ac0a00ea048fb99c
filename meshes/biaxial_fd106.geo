// Unstructured Q8 mesh of the biaxial sample (width 1, height 2), our stand-in for the
// paper's FD106: 104 quadrangles (8 x 12 boundary divisions; gmsh 4.8.4 gives 101-111
// for nearby choices and never exactly 106).
// Make it (gmsh 4.8.4, Debian 12):
//   gmsh -2 -format msh41 biaxial_fd106.geo -o biaxial_fd106.msh
//   gmsh -2 -format msh22 biaxial_fd106.geo -o biaxial_fd106_v22.msh
// Mesh.SecondOrderIncomplete=1 turns the 9-node quads into 8-node serendipity quads.
lc = 0.15;
NW = 8;
NH = 12;
Point(1) = {0, 0, 0, lc};
Point(2) = {1, 0, 0, lc};
Point(3) = {1, 2, 0, lc};
Point(4) = {0, 2, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = NW + 1; // boundary divisions fix the element count
Transfinite Curve{2, 4} = NH + 1;
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
Physical Surface("domain") = {1};
Mesh.Algorithm = 5;            // Delaunay (8, quad-frontal, crashes in Debian's gmsh 4.8.4)
Mesh.RecombinationAlgorithm = 1; // blossom: all quadrangles
Mesh.RecombineAll = 1;
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
Mesh.RandomSeed = 1;
