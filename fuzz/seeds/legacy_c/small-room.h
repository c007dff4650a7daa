/* A small legacy construction file for the fuzzer: one room with a ceiling. */
/* modelsight: units inch; vision_to_robot -90 0.0 98.0 plus_y */
WORLD *make_world()
{
W = add_world("room", 1);
H1 = add_ph("room", 1, W, 1, 0);
H1P1 = add_pg(H1, 0.0, 1, 0);
H1P1V1 = add_vertex(H1P1, 0.0, 0.0);
H1P1V2 = add_vertex(H1P1, 0.0, 100.0); /* door */
H1P1V3 = add_vertex(H1P1, 98.0, 100.0);
H1P1V4 = add_vertex(H1P1, 98.0, 0.0);
H1P2 = add_pg(H1, 102.0, 0, 1); /* ceiling */
H1P2V1 = add_vertex(H1P2, 0.0, 0.0);
H1P2V2 = add_vertex(H1P2, 0.0, 100.0);
H1P2V3 = add_vertex(H1P2, 98.0, 100.0);
H1P2V4 = add_vertex(H1P2, 98.0, 0.0);
return W;
}
