/* FILE: 5th.h
   AUTHORS: LT James Stein / LT Mark DeClue
   THESIS ADVISOR: Dr. Kanayama
   CALLS TO FILES: 2d+.h
   COMMENTS: This is the construction file for the 2d+ model of the
   5th floor Spanagel Hall (1st half only - up to glass double doors). All
   coordinates are in inches while all angles are in degrees.
   The main function "make_world" is called to
   build the model using function calls to file 2d+.h. Type definitions for
   WORLD, POLYHEDRON, POLYGON, and VERTEX can be found at the top of this
   file also. Notice that the floor of H1 is one huge, concave polygon which
   makes up the floor to the hallway as well as all of the office floors. To
   this floor numerous ceilings are added for offices, door jams, and main
   corridors. Doors, lights, and molding strips are then added to the model
   as separate polyhedra. */
/* What C never said, for `modelsight world import-c`: the file is in inches, and
   (thesis IV.A.3) a vision pose (x1, y1, theta1) is (y1, w - x1, theta1) in the
   robot's frame with w = 98.0 in: a -90 deg rotation, then (0, 98) in. Vision
   headings are measured counter-clockwise from +y (0 looks down the hall). */
/* modelsight: units inch; vision_to_robot -90 0.0 98.0 plus_y */
WORLD *make_world()
{
/* The declaration block of the original (WORLD *W; POLYHEDRON *H1, ..., *H48; POLYGON *H1P1, ...; VERTEX *H1P1V1, ..., last_v;) is omitted: it is badly OCR-damaged and the importer does not need it. */
/* Clean transcription of 5th.h (Appendix A of the 1993 thesis) from OCR text. Comments marked RECONSTRUCTED repair OCR damage, CORRECTED fix real mistakes in the printed data, UNCERTAIN flag doubtful values kept as printed; see RECONSTRUCTIONS.md. */
W = add_world("5th_floor", 9);
H1 = add_ph("front_hall", 10, W, 1, 0);
H1P1 = add_pg(H1, 0.0, 1, 0);
H1P1V1 = add_vertex(H1P1, 0.0, 0.0);
H1P1V2 = add_vertex(H1P1, 0.0, 239.5); /* rm 506 */
H1P1V2a = add_vertex(H1P1, -5.3, 239.5);
H1P1V2b = add_vertex(H1P1, -5.3, 203.3);
H1P1V2c = add_vertex(H1P1, -244.1, 203.3);
H1P1V2d = add_vertex(H1P1, -244.1, 309.4);
H1P1V2e = add_vertex(H1P1, -5.3, 309.4);
H1P1V2f = add_vertex(H1P1, -5.3, 275.2);
H1P1V3 = add_vertex(H1P1, 0.0, 275.2);
H1P1V4 = add_vertex(H1P1, 0.0, 713.7); /* rm 510 */
H1P1V4a = add_vertex(H1P1, -5.3, 713.7);
H1P1V4b = add_vertex(H1P1, -5.3, 677.5);
H1P1V4c = add_vertex(H1P1, -244.1, 677.5);
H1P1V4d = add_vertex(H1P1, -244.1, 783.6);
H1P1V4e = add_vertex(H1P1, -5.3, 783.6);
H1P1V4f = add_vertex(H1P1, -5.3, 749.4);
H1P1V5 = add_vertex(H1P1, 0.0, 749.4);
H1P1V6 = add_vertex(H1P1, 0.0, 825.9); /* rm 512 */
H1P1V6a = add_vertex(H1P1, -5.3, 825.9);
H1P1V6b = add_vertex(H1P1, -5.3, 789.7);
H1P1V6c = add_vertex(H1P1, -244.1, 789.7);
H1P1V6d = add_vertex(H1P1, -244.1, 895.8);
H1P1V6e = add_vertex(H1P1, -5.3, 895.8);
H1P1V6f = add_vertex(H1P1, -5.3, 861.6);
H1P1V7 = add_vertex(H1P1, 0.0, 861.6);
H1P1V8 = add_vertex(H1P1, 0.0, 937.5); /* rm 514 */
H1P1V8a = add_vertex(H1P1, -5.3, 937.5);
H1P1V8b = add_vertex(H1P1, -5.3, 901.3);
H1P1V8c = add_vertex(H1P1, -244.1, 901.3);
H1P1V8d = add_vertex(H1P1, -244.1, 1007.4);
H1P1V8e = add_vertex(H1P1, -5.3, 1007.4);
H1P1V8f = add_vertex(H1P1, -5.3, 973.2);
H1P1V9 = add_vertex(H1P1, 0.0, 973.2);
H1P1V10 = add_vertex(H1P1, 0.0, 1049.7); /* rm 516 */
H1P1V10a = add_vertex(H1P1, -5.3, 1049.7);
H1P1V10b = add_vertex(H1P1, -5.3, 1013.5);
H1P1V10c = add_vertex(H1P1, -244.1, 1013.5);
H1P1V10d = add_vertex(H1P1, -244.1, 1119.6);
H1P1V10e = add_vertex(H1P1, -5.3, 1119.6);
H1P1V10f = add_vertex(H1P1, -5.3, 1085.4);
H1P1V11 = add_vertex(H1P1, 0.0, 1085.4);
H1P1V12 = add_vertex(H1P1, 0.0, 1161.7); /* rm 518 */
H1P1V12a = add_vertex(H1P1, -5.3, 1161.7);
H1P1V12b = add_vertex(H1P1, -5.3, 1125.5);
H1P1V12c = add_vertex(H1P1, -244.1, 1125.5);
H1P1V12d = add_vertex(H1P1, -244.1, 1231.6);
H1P1V12e = add_vertex(H1P1, -5.3, 1231.6);
H1P1V12f = add_vertex(H1P1, -5.3, 1197.4);
H1P1V13 = add_vertex(H1P1, 0.0, 1197.4);
H1P1V14 = add_vertex(H1P1, 0.0, 1273.4); /* rm 520 */
H1P1V14a = add_vertex(H1P1, -5.3, 1273.4);
H1P1V14b = add_vertex(H1P1, -5.3, 1237.2);
H1P1V14c = add_vertex(H1P1, -244.1, 1237.2);
H1P1V14d = add_vertex(H1P1, -244.1, 1343.3);
H1P1V14e = add_vertex(H1P1, -5.3, 1343.3);
H1P1V14f = add_vertex(H1P1, -5.3, 1309.1);
H1P1V15 = add_vertex(H1P1, 0.0, 1309.1);
H1P1V16 = add_vertex(H1P1, 0.0, 1429.6); /* rm 522R */ /* RECONSTRUCTED: OCR showed add_vertex(H1^{1}, ...) -> H1P1, because every vertex of the floor polygon H1P1 is added to H1P1 */
H1P1V16a = add_vertex(H1P1, -5.3, 1429.6); /* RECONSTRUCTED: OCR showed add_vertex(H171, ...) -> H1P1, because every vertex of the floor polygon H1P1 is added to H1P1 */
H1P1V16b = add_vertex(H1P1, -5.3, 1393.4);
H1P1V16c = add_vertex(H1P1, -244.1, 1393.4);
H1P1V16d = add_vertex(H1P1, -244.1, 1479.9); /* CORRECTED: thesis printed (-244.1, 1499.5); room 522R overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1479.9 leaving a 6.1 in wall (far wall of room 522R, FD1 begins at y = 1486.0; the jamb side V16e-V16f (x = -5.3) now ends at y = 1479.9, before the FD1 jamb at y = 1488.0) */
H1P1V16e = add_vertex(H1P1, -5.3, 1479.9); /* CORRECTED: thesis printed (-5.3, 1499.5); room 522R overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1479.9 leaving a 6.1 in wall (far wall of room 522R, FD1 begins at y = 1486.0; the jamb side V16e-V16f (x = -5.3) now ends at y = 1479.9, before the FD1 jamb at y = 1488.0) */
H1P1V16f = add_vertex(H1P1, -5.3, 1461.3);
H1P1V17 = add_vertex(H1P1, 0.0, 1461.3);
H1P1V18 = add_vertex(H1P1, 0.0, 1488.0); /* FD #1 */
H1P1V18a = add_vertex(H1P1, -5.5, 1488.0);
H1P1V18b = add_vertex(H1P1, -5.5, 1486.0);
H1P1V18c = add_vertex(H1P1, -50.0, 1486.0);
H1P1V18d = add_vertex(H1P1, -50.0, 1562.0);
H1P1V18e = add_vertex(H1P1, -5.5, 1562.0);
H1P1V18f = add_vertex(H1P1, -5.5, 1560.0);
H1P1V19 = add_vertex(H1P1, 0.0, 1560.0);
H1P1V20 = add_vertex(H1P1, 0.0, 1583.3); /* rm 524 */
H1P1V20a = add_vertex(H1P1, -5.3, 1583.3);
H1P1V20b = add_vertex(H1P1, -5.3, 1568.1); /* CORRECTED: thesis printed (-5.3, 1547.1); room 524 overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1568.1 leaving a 6.1 in wall (near wall of room 524, FD1 ends at y = 1562.0; the jamb side V20a-V20b (x = -5.3) now ends at y = 1568.1, after the FD1 jamb at y = 1560.0) */
H1P1V20c = add_vertex(H1P1, -244.1, 1568.1); /* CORRECTED: thesis printed (-244.1, 1547.1); room 524 overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1568.1 leaving a 6.1 in wall (near wall of room 524, FD1 ends at y = 1562.0; the jamb side V20a-V20b (x = -5.3) now ends at y = 1568.1, after the FD1 jamb at y = 1560.0) */
H1P1V20d = add_vertex(H1P1, -244.1, 1644.3); /* CORRECTED: thesis printed (-244.1, 1653.2); room 524 overlapped the water cooler alcove (the thesis's room outlines are approximate); wall moved to y = 1644.3 leaving a 6.1 in wall (far wall of room 524, the alcove begins at y = 1650.4; the jamb side V20e-V20f (x = -5.3) now ends at y = 1644.3) */
H1P1V20e = add_vertex(H1P1, -5.3, 1644.3); /* CORRECTED: thesis printed (-5.3, 1653.2); room 524 overlapped the water cooler alcove (the thesis's room outlines are approximate); wall moved to y = 1644.3 leaving a 6.1 in wall (far wall of room 524, the alcove begins at y = 1650.4; the jamb side V20e-V20f (x = -5.3) now ends at y = 1644.3) */
H1P1V20f = add_vertex(H1P1, -5.3, 1619.0);
H1P1V21 = add_vertex(H1P1, 0.0, 1619.0);
H1P1V22 = add_vertex(H1P1, 0.0, 1650.4); /* water cooler */
H1P1V22a = add_vertex(H1P1, -30.0, 1650.4);
H1P1V22b = add_vertex(H1P1, -30.0, 1684.5);
H1P1V23 = add_vertex(H1P1, 0.0, 1684.5);
H1P1V24 = add_vertex(H1P1, 0.0, 1754.5); /* rm 526R */
H1P1V24a = add_vertex(H1P1, -5.3, 1754.5);
H1P1V24b = add_vertex(H1P1, -5.3, 1718.3);
H1P1V24c = add_vertex(H1P1, -244.1, 1718.3);
H1P1V24d = add_vertex(H1P1, -244.1, 1790.0);
H1P1V24e = add_vertex(H1P1, -5.3, 1790.0);
H1P1V24f = add_vertex(H1P1, -5.3, 1786.2);
H1P1V25 = add_vertex(H1P1, 0.0, 1786.2);
H1P1V26 = add_vertex(H1P1, 0.0, 1836.4); /* rm 528A */
H1P1V26a = add_vertex(H1P1, -5.3, 1836.4);
H1P1V26b = add_vertex(H1P1, -5.3, 1800.2);
H1P1V26c = add_vertex(H1P1, -244.1, 1800.2);
H1P1V26d = add_vertex(H1P1, -244.1, 1875.0);
H1P1V26e = add_vertex(H1P1, -5.3, 1875.0);
H1P1V26f = add_vertex(H1P1, -5.3, 1872.1);
H1P1V27 = add_vertex(H1P1, 0.0, 1872.1);
H1P1V28 = add_vertex(H1P1, 0.0, 1919.1); /* rm 528B */
H1P1V28a = add_vertex(H1P1, -5.3, 1919.1);
H1P1V28b = add_vertex(H1P1, -5.3, 1882.9);
H1P1V28c = add_vertex(H1P1, -244.1, 1882.9);
H1P1V28d = add_vertex(H1P1, -244.1, 1989.0);
H1P1V28e = add_vertex(H1P1, -5.3, 1989.0);
H1P1V28f = add_vertex(H1P1, -5.3, 1954.8);
H1P1V29 = add_vertex(H1P1, 0.0, 1954.8);
H1P1V30 = add_vertex(H1P1, 0.0, 2030.4); /* rm 530A */
H1P1V30a = add_vertex(H1P1, -5.3, 2030.4);
H1P1V30b = add_vertex(H1P1, -5.3, 1994.2);
H1P1V30c = add_vertex(H1P1, -244.1, 1994.2);
H1P1V30d = add_vertex(H1P1, -244.1, 2100.3);
H1P1V30e = add_vertex(H1P1, -5.3, 2100.3);
H1P1V30f = add_vertex(H1P1, -5.3, 2066.1);
H1P1V31 = add_vertex(H1P1, 0.0, 2066.1);
H1P1V32 = add_vertex(H1P1, 0.0, 2195.1); /* rm 530B */
H1P1V32a = add_vertex(H1P1, -5.3, 2195.1);
H1P1V32b = add_vertex(H1P1, -5.3, 2158.8);
H1P1V32c = add_vertex(H1P1, -244.1, 2158.8);
H1P1V32d = add_vertex(H1P1, -244.1, 2250.0);
H1P1V32e = add_vertex(H1P1, -5.3, 2250.0);
H1P1V32f = add_vertex(H1P1, -5.3, 2230.8);
H1P1V33 = add_vertex(H1P1, 0.0, 2230.8);
H1P1V34 = add_vertex(H1P1, 0.0, 2253.8); /* rm 530C */
H1P1V34a = add_vertex(H1P1, -5.3, 2253.8);
H1P1V34b = add_vertex(H1P1, -5.3, 2251.0);
H1P1V34c = add_vertex(H1P1, -244.1, 2251.0);
H1P1V34d = add_vertex(H1P1, -244.1, 2350.0);
H1P1V34e = add_vertex(H1P1, -5.3, 2350.0);
H1P1V34f = add_vertex(H1P1, -5.3, 2289.5);
H1P1V35 = add_vertex(H1P1, 0.0, 2289.5);
H1P1V36 = add_vertex(H1P1, 0.0, 2351.2);
H1P1V37 = add_vertex(H1P1, 98.0, 2351.2);
H1P1V38 = add_vertex(H1P1, 98.0, 2171.9); /* rm 421 */
H1P1V38a = add_vertex(H1P1, 103.3, 2171.9);
H1P1V38b = add_vertex(H1P1, 103.3, 2206.6);
H1P1V38c = add_vertex(H1P1, 342.1, 2206.6);
H1P1V38d = add_vertex(H1P1, 342.1, 2099.5);
H1P1V38e = add_vertex(H1P1, 103.3, 2099.5);
H1P1V38f = add_vertex(H1P1, 103.3, 2136.2);
H1P1V39 = add_vertex(H1P1, 98.0, 2136.2);
H1P1V40 = add_vertex(H1P1, 98.0, 1937.7); /* rm 531 */
H1P1V40a = add_vertex(H1P1, 103.3, 1937.7);
H1P1V40b = add_vertex(H1P1, 103.3, 1972.7);
H1P1V40c = add_vertex(H1P1, 342.1, 1972.7);
H1P1V40d = add_vertex(H1P1, 342.1, 1865.6);
H1P1V40e = add_vertex(H1P1, 103.3, 1865.6);
H1P1V40f = add_vertex(H1P1, 103.3, 1877.7);
H1P1V41 = add_vertex(H1P1, 98.0, 1877.7);
H1P1V42 = add_vertex(H1P1, 98.0, 1744.5); /* rm 529 */
H1P1V42a = add_vertex(H1P1, 103.3, 1744.5);
H1P1V42b = add_vertex(H1P1, 103.3, 1779.5);
H1P1V42c = add_vertex(H1P1, 342.1, 1779.5);
H1P1V42d = add_vertex(H1P1, 342.1, 1672.4);
H1P1V42e = add_vertex(H1P1, 103.3, 1672.4);
H1P1V42f = add_vertex(H1P1, 103.3, 1684.5);
H1P1V43 = add_vertex(H1P1, 98.0, 1684.5);
H1P1V44 = add_vertex(H1P1, 98.0, 1522.4); /* rm 527 */
H1P1V44a = add_vertex(H1P1, 103.3, 1522.4);
H1P1V44b = add_vertex(H1P1, 103.3, 1557.4);
H1P1V44c = add_vertex(H1P1, 342.1, 1557.4);
H1P1V44d = add_vertex(H1P1, 342.1, 1450.3);
H1P1V44e = add_vertex(H1P1, 103.3, 1450.3);
H1P1V44f = add_vertex(H1P1, 103.3, 1462.4);
H1P1V45 = add_vertex(H1P1, 98.0, 1462.4);
H1P1V46 = add_vertex(H1P1, 98.0, 1342.7); /* rm 525 */
H1P1V46a = add_vertex(H1P1, 103.3, 1342.7);
H1P1V46b = add_vertex(H1P1, 103.3, 1377.7);
H1P1V46c = add_vertex(H1P1, 342.1, 1377.7);
H1P1V46d = add_vertex(H1P1, 342.1, 1270.6);
H1P1V46e = add_vertex(H1P1, 103.3, 1270.6);
H1P1V46f = add_vertex(H1P1, 103.3, 1307.0);
H1P1V47 = add_vertex(H1P1, 98.0, 1307.0);
H1P1V48 = add_vertex(H1P1, 98.0, 1118.8); /* rm 523 */
H1P1V48a = add_vertex(H1P1, 103.3, 1118.8);
H1P1V48b = add_vertex(H1P1, 103.3, 1153.8);
H1P1V48c = add_vertex(H1P1, 342.1, 1153.8);
H1P1V48d = add_vertex(H1P1, 342.1, 1046.7);
H1P1V48e = add_vertex(H1P1, 103.3, 1046.7);
H1P1V48f = add_vertex(H1P1, 103.3, 1083.1);
H1P1V49 = add_vertex(H1P1, 98.0, 1083.1);
H1P1V50 = add_vertex(H1P1, 98.0, 796.1); /* rm 521 */
H1P1V50a = add_vertex(H1P1, 103.3, 796.1);
H1P1V50b = add_vertex(H1P1, 103.3, 831.1);
H1P1V50c = add_vertex(H1P1, 342.1, 831.1);
H1P1V50d = add_vertex(H1P1, 342.1, 724.0);
H1P1V50e = add_vertex(H1P1, 103.3, 724.0);
H1P1V50f = add_vertex(H1P1, 103.3, 760.4);
H1P1V51 = add_vertex(H1P1, 98.0, 760.4);
H1P1V52 = add_vertex(H1P1, 98.0, 564.5); /* rm 519 */
H1P1V52a = add_vertex(H1P1, 103.3, 564.5);
H1P1V52b = add_vertex(H1P1, 103.3, 599.5);
H1P1V52c = add_vertex(H1P1, 342.1, 599.5);
H1P1V52d = add_vertex(H1P1, 342.1, 492.4);
H1P1V52e = add_vertex(H1P1, 103.3, 492.4);
H1P1V52f = add_vertex(H1P1, 103.3, 528.8);
H1P1V53 = add_vertex(H1P1, 98.0, 528.8);
H1P1V54 = add_vertex(H1P1, 98.0, 413.9); /* corners */
H1P1V55 = add_vertex(H1P1, 257.9, 413.9); /* rm ? */
H1P1V55a = add_vertex(H1P1, 257.9, 419.2);
H1P1V55b = add_vertex(H1P1, 221.7, 419.2);
H1P1V55c = add_vertex(H1P1, 221.7, 486.3); /* CORRECTED: thesis printed (221.7, 500.0); room ? overlapped room 519 (the thesis's room outlines are approximate); wall moved to y = 486.3 leaving a 6.1 in wall (far wall of room ?, room 519 begins at y = 492.4; both are rooms and either wall would move 13.7 in; trimming room ? takes 13.7 x 78.3 in of floor, trimming room 519 (near wall to y = 506.1) would take 13.7 x 238.8 in, so room ? is trimmed) */
H1P1V55d = add_vertex(H1P1, 300.0, 486.3); /* CORRECTED: thesis printed (300.0, 500.0); room ? overlapped room 519 (the thesis's room outlines are approximate); wall moved to y = 486.3 leaving a 6.1 in wall (far wall of room ?, room 519 begins at y = 492.4; both are rooms and either wall would move 13.7 in; trimming room ? takes 13.7 x 78.3 in of floor, trimming room 519 (near wall to y = 506.1) would take 13.7 x 238.8 in, so room ? is trimmed) */
H1P1V55e = add_vertex(H1P1, 300.0, 419.2);
H1P1V55f = add_vertex(H1P1, 293.9, 419.2);
H1P1V56 = add_vertex(H1P1, 293.9, 413.9);
H1P1V57 = add_vertex(H1P1, 337.5, 413.9);
H1P1V58 = add_vertex(H1P1, 337.5, 402.6); /* office */
H1P1V58a = add_vertex(H1P1, 342.8, 402.6);
H1P1V58b = add_vertex(H1P1, 342.8, 600.0);
H1P1V58c = add_vertex(H1P1, 449.9, 600.0);
H1P1V58d = add_vertex(H1P1, 449.9, 330.0);
H1P1V58e = add_vertex(H1P1, 342.8, 330.0);
H1P1V58f = add_vertex(H1P1, 342.8, 342.6);
H1P1V59 = add_vertex(H1P1, 337.5, 342.6);
H1P1V60 = add_vertex(H1P1, 337.5, 310.2); /* rm 511 */
H1P1V60a = add_vertex(H1P1, 342.8, 310.2);
H1P1V60b = add_vertex(H1P1, 342.8, 315.0);
H1P1V60c = add_vertex(H1P1, 449.9, 315.0);
H1P1V60d = add_vertex(H1P1, 449.9, 0.0);
H1P1V60e = add_vertex(H1P1, 342.8, 0.0);
H1P1V60f = add_vertex(H1P1, 342.8, 274.5);
H1P1V61 = add_vertex(H1P1, 337.5, 274.5);
H1P1V62 = add_vertex(H1P1, 337.5, 267.4);
H1P1V63 = add_vertex(H1P1, 306.9, 267.4); /* elev 1 (left) */
H1P1V63a = add_vertex(H1P1, 306.9, 267.7);
H1P1V63b = add_vertex(H1P1, 303.9, 267.7);
H1P1V63c = add_vertex(H1P1, 303.9, 255.7);
H1P1V63d = add_vertex(H1P1, 277.9, 255.7);
H1P1V63e = add_vertex(H1P1, 251.9, 255.7);
H1P1V63f = add_vertex(H1P1, 251.9, 267.7);
H1P1V63g = add_vertex(H1P1, 248.9, 267.7);
H1P1V64 = add_vertex(H1P1, 248.9, 267.4);
H1P1V65 = add_vertex(H1P1, 192.2, 267.4); /* elev 2 */
H1P1V65a = add_vertex(H1P1, 192.2, 267.7);
H1P1V65b = add_vertex(H1P1, 189.2, 267.7);
H1P1V65c = add_vertex(H1P1, 189.2, 255.7);
H1P1V65d = add_vertex(H1P1, 163.2, 255.7);
H1P1V65e = add_vertex(H1P1, 137.2, 255.7);
H1P1V65f = add_vertex(H1P1, 137.2, 267.7);
H1P1V65g = add_vertex(H1P1, 134.2, 267.7);
H1P1V66 = add_vertex(H1P1, 134.2, 267.4);
H1P1V67 = add_vertex(H1P1, 98.0, 267.4);
H1P1V68 = add_vertex(H1P1, 98.0, 100.0); /* stairwell */
H1P1V68a = add_vertex(H1P1, 103.3, 100.0);
H1P1V68b = add_vertex(H1P1, 103.3, 125.0);
H1P1V68c = add_vertex(H1P1, 150.0, 125.0);
H1P1V68d = add_vertex(H1P1, 150.0, 40.0);
H1P1V68e = add_vertex(H1P1, 103.3, 40.0);
H1P1V68f = add_vertex(H1P1, 103.3, 64.3);
H1P1V69 = add_vertex(H1P1, 98.0, 64.3);
H1P1V70 = add_vertex(H1P1, 98.0, 0.0);
H1P2 = add_pg(H1, 102.0, 0, 1); /* main ceiling */
H1P2V1 = add_vertex(H1P2, 0.0, 0.0);
H1P2V2 = add_vertex(H1P2, 0.0, 2351.2);
H1P2V3 = add_vertex(H1P2, 98.0, 2351.2);
H1P2V4 = add_vertex(H1P2, 98.0, 0.0);
H1P3 = add_pg(H1, 113.3, 0, 1); /* elev ceiling */
H1P3V1 = add_vertex(H1P3, 98.0, 267.4);
H1P3V2 = add_vertex(H1P3, 98.0, 413.9);
H1P3V3 = add_vertex(H1P3, 337.5, 413.9);
H1P3V4 = add_vertex(H1P3, 337.5, 267.4);
H1P4 = add_pg(H1, 84.0, 0, 1); /* rm 506 door jam ceiling */
H1P4V1 = add_vertex(H1P4, 0.0, 239.5);
H1P4V2 = add_vertex(H1P4, -5.3, 239.5);
H1P4V3 = add_vertex(H1P4, -5.3, 275.2);
H1P4V4 = add_vertex(H1P4, 0.0, 275.2);
/* rm 510 door jam ceiling */
H1P5 = add_pg(H1, 84.0, 0, 1);
H1P5V1 = add_vertex(H1P5, 0.0, 713.7);
H1P5V2 = add_vertex(H1P5, -5.3, 713.7);
H1P5V3 = add_vertex(H1P5, -5.3, 749.4);
H1P5V4 = add_vertex(H1P5, 0.0, 749.4);
H1P6 = add_pg(H1, 84.0, 0, 1); /* rm 512 door jam ceiling */
H1P6V1 = add_vertex(H1P6, 0.0, 825.9);
H1P6V2 = add_vertex(H1P6, -5.3, 825.9);
H1P6V3 = add_vertex(H1P6, -5.3, 861.6);
H1P6V4 = add_vertex(H1P6, 0.0, 861.6);
H1P7 = add_pg(H1, 84.0, 0, 1); /* rm 514 door jam ceiling */
H1P7V1 = add_vertex(H1P7, 0.0, 937.5);
H1P7V2 = add_vertex(H1P7, -5.3, 937.5);
H1P7V3 = add_vertex(H1P7, -5.3, 973.2);
H1P7V4 = add_vertex(H1P7, 0.0, 973.2);
H1P8 = add_pg(H1, 84.0, 0, 1); /* rm 516 door jam ceiling */
H1P8V1 = add_vertex(H1P8, 0.0, 1049.7);
H1P8V2 = add_vertex(H1P8, -5.3, 1049.7);
H1P8V3 = add_vertex(H1P8, -5.3, 1085.4);
H1P8V4 = add_vertex(H1P8, 0.0, 1085.4);
H1P9 = add_pg(H1, 84.0, 0, 1); /* rm 518 door jam ceiling */
H1P9V1 = add_vertex(H1P9, 0.0, 1161.7);
H1P9V2 = add_vertex(H1P9, -5.3, 1161.7);
H1P9V3 = add_vertex(H1P9, -5.3, 1197.4);
H1P9V4 = add_vertex(H1P9, 0.0, 1197.4);
/* rm 520 door jam ceiling */
H1P10 = add_pg(H1, 84.0, 0, 1);
H1P10V1 = add_vertex(H1P10, 0.0, 1273.4);
H1P10V2 = add_vertex(H1P10, -5.3, 1273.4);
H1P10V3 = add_vertex(H1P10, -5.3, 1309.1);
H1P10V4 = add_vertex(H1P10, 0.0, 1309.1);
H1P11 = add_pg(H1, 84.0, 0, 1); /* rm 522R door jam ceiling */
H1P11V1 = add_vertex(H1P11, 0.0, 1429.6);
H1P11V2 = add_vertex(H1P11, -5.3, 1429.6);
H1P11V3 = add_vertex(H1P11, -5.3, 1461.3);
H1P11V4 = add_vertex(H1P11, 0.0, 1461.3);
H1P12 = add_pg(H1, 84.0, 0, 1); /* rm FD 1 door jam ceiling */
H1P12V1 = add_vertex(H1P12, 0.0, 1488.0);
H1P12V2 = add_vertex(H1P12, -5.5, 1488.0);
H1P12V3 = add_vertex(H1P12, -5.5, 1560.0);
H1P12V4 = add_vertex(H1P12, 0.0, 1560.0);
H1P13 = add_pg(H1, 84.0, 0, 1); /* rm 524 door jam ceiling */
H1P13V1 = add_vertex(H1P13, 0.0, 1583.3);
H1P13V2 = add_vertex(H1P13, -5.3, 1583.3);
H1P13V3 = add_vertex(H1P13, -5.3, 1619.0);
H1P13V4 = add_vertex(H1P13, 0.0, 1619.0);
H1P14 = add_pg(H1, 84.0, 0, 1); /* 526R ceiling */
H1P14V1 = add_vertex(H1P14, 0.0, 1754.5);
H1P14V2 = add_vertex(H1P14, -5.3, 1754.5);
H1P14V3 = add_vertex(H1P14, -5.3, 1786.2);
H1P14V4 = add_vertex(H1P14, 0.0, 1786.2);
H1P15 = add_pg(H1, 84.0, 0, 1); /* rm 528A door jam ceiling */
H1P15V1 = add_vertex(H1P15, 0.0, 1836.4);
H1P15V2 = add_vertex(H1P15, -5.3, 1836.4);
H1P15V3 = add_vertex(H1P15, -5.3, 1872.1);
H1P15V4 = add_vertex(H1P15, 0.0, 1872.1);
H1P16 = add_pg(H1, 84.0, 0, 1); /* rm 528B door jam ceiling */
H1P16V1 = add_vertex(H1P16, 0.0, 1919.1);
H1P16V2 = add_vertex(H1P16, -5.3, 1919.1);
H1P16V3 = add_vertex(H1P16, -5.3, 1954.8);
H1P16V4 = add_vertex(H1P16, 0.0, 1954.8);
H1P17 = add_pg(H1, 84.0, 0, 1); /* rm 530A door jam ceiling */
H1P17V1 = add_vertex(H1P17, 0.0, 2030.4);
H1P17V2 = add_vertex(H1P17, -5.3, 2030.4);
H1P17V3 = add_vertex(H1P17, -5.3, 2066.1);
H1P17V4 = add_vertex(H1P17, 0.0, 2066.1);
H1P18 = add_pg(H1, 84.0, 0, 1); /* rm 530B door jam ceiling */
H1P18V1 = add_vertex(H1P18, 0.0, 2195.1);
H1P18V2 = add_vertex(H1P18, -5.3, 2195.1);
H1P18V3 = add_vertex(H1P18, -5.3, 2230.8);
H1P18V4 = add_vertex(H1P18, 0.0, 2230.8);
H1P19 = add_pg(H1, 84.0, 0, 1); /* rm 530C door jam ceiling */
H1P19V1 = add_vertex(H1P19, 0.0, 2253.8);
H1P19V2 = add_vertex(H1P19, -5.3, 2253.8);
H1P19V3 = add_vertex(H1P19, -5.3, 2289.5);
H1P19V4 = add_vertex(H1P19, 0.0, 2289.5);
H1P20 = add_pg(H1, 84.0, 0, 1); /* rm 421 door jam ceiling */
H1P20V1 = add_vertex(H1P20, 98.0, 2171.9);
H1P20V2 = add_vertex(H1P20, 103.3, 2171.9);
H1P20V3 = add_vertex(H1P20, 103.3, 2136.2);
H1P20V4 = add_vertex(H1P20, 98.0, 2136.2);
H1P21 = add_pg(H1, 84.0, 0, 1); /* rm 531 door jam ceiling */
H1P21V1 = add_vertex(H1P21, 98.0, 1937.7);
H1P21V2 = add_vertex(H1P21, 103.3, 1937.7);
H1P21V3 = add_vertex(H1P21, 103.3, 1877.7);
H1P21V4 = add_vertex(H1P21, 98.0, 1877.7);
/* rm 529 door jam ceiling */
H1P22 = add_pg(H1, 84.0, 0, 1);
H1P22V1 = add_vertex(H1P22, 98.0, 1744.5);
H1P22V2 = add_vertex(H1P22, 103.3, 1744.5);
H1P22V3 = add_vertex(H1P22, 103.3, 1684.5);
H1P22V4 = add_vertex(H1P22, 98.0, 1684.5);
H1P23 = add_pg(H1, 84.0, 0, 1); /* rm 527 door jam ceiling */
H1P23V1 = add_vertex(H1P23, 98.0, 1522.4);
H1P23V2 = add_vertex(H1P23, 103.3, 1522.4);
H1P23V3 = add_vertex(H1P23, 103.3, 1462.4);
H1P23V4 = add_vertex(H1P23, 98.0, 1462.4);
H1P24 = add_pg(H1, 84.0, 0, 1); /* rm 525 door jam ceiling */
H1P24V1 = add_vertex(H1P24, 98.0, 1342.7);
H1P24V2 = add_vertex(H1P24, 103.3, 1342.7);
H1P24V3 = add_vertex(H1P24, 103.3, 1307.0); /* RECONSTRUCTED: OCR showed 103.0 -> 103.3, because this door jam ceiling repeats floor vertex H1P1V46f (103.3, 1307.0) and is joined to it by add_edge(H1P1V46f, H1P24V3); every east-side jamb uses x = 103.3 (may also be a typo in the thesis itself; the value is fixed either way) */
H1P24V4 = add_vertex(H1P24, 98.0, 1307.0);
H1P25 = add_pg(H1, 84.0, 0, 1); /* rm 523 door jam ceiling */
H1P25V1 = add_vertex(H1P25, 98.0, 1118.8);
H1P25V2 = add_vertex(H1P25, 103.3, 1118.8);
H1P25V3 = add_vertex(H1P25, 103.3, 1083.1);
H1P25V4 = add_vertex(H1P25, 98.0, 1083.1);
H1P26 = add_pg(H1, 84.0, 0, 1); /* rm 521 door jam ceiling */
H1P26V1 = add_vertex(H1P26, 98.0, 796.1);
H1P26V2 = add_vertex(H1P26, 103.3, 796.1);
H1P26V3 = add_vertex(H1P26, 103.3, 760.4);
H1P26V4 = add_vertex(H1P26, 98.0, 760.4);
H1P27 = add_pg(H1, 84.0, 0, 1); /* rm 519 door jam ceiling */
H1P27V1 = add_vertex(H1P27, 98.0, 564.5);
H1P27V2 = add_vertex(H1P27, 103.3, 564.5);
H1P27V3 = add_vertex(H1P27, 103.3, 528.8);
H1P27V4 = add_vertex(H1P27, 98.0, 528.8);
H1P28 = add_pg(H1, 84.0, 0, 1); /* rm ? door jam ceiling */
H1P28V1 = add_vertex(H1P28, 257.9, 413.9);
H1P28V2 = add_vertex(H1P28, 257.9, 419.2);
H1P28V3 = add_vertex(H1P28, 293.9, 419.2);
H1P28V4 = add_vertex(H1P28, 293.9, 413.9);
H1P29 = add_pg(H1, 84.0, 0, 1); /* office door jam ceiling */
H1P29V1 = add_vertex(H1P29, 337.5, 402.6);
H1P29V2 = add_vertex(H1P29, 342.8, 402.6);
H1P29V3 = add_vertex(H1P29, 342.8, 342.6);
H1P29V4 = add_vertex(H1P29, 337.5, 342.6);
H1P30 = add_pg(H1, 84.0, 0, 1); /* rm 511 door jam ceiling */
H1P30V1 = add_vertex(H1P30, 337.5, 310.2);
H1P30V2 = add_vertex(H1P30, 342.8, 310.2);
H1P30V3 = add_vertex(H1P30, 342.8, 274.5);
H1P30V4 = add_vertex(H1P30, 337.5, 274.5);
H1P31 = add_pg(H1, 83.8, 0, 1); /* elev 1 door jam ceiling */ /* RECONSTRUCTED: OCR showed add_gg -> add_pg, because the statement creates polygon H1P31 of H1 */
H1P31V1 = add_vertex(H1P31, 303.9, 267.7);
H1P31V2 = add_vertex(H1P31, 303.9, 255.7);
H1P31V3 = add_vertex(H1P31, 277.9, 255.7);
H1P31V4 = add_vertex(H1P31, 251.9, 255.7);
H1P31V5 = add_vertex(H1P31, 251.9, 267.7);
H1P32 = add_pg(H1, 83.8, 0, 1); /* elev 2 door jam ceiling */
H1P32V1 = add_vertex(H1P32, 189.2, 267.7);
H1P32V2 = add_vertex(H1P32, 189.2, 255.7);
H1P32V3 = add_vertex(H1P32, 163.2, 255.7);
H1P32V4 = add_vertex(H1P32, 137.2, 255.7);
H1P32V5 = add_vertex(H1P32, 137.2, 267.7);
H1P63 = add_pg(H1, 86.8, 0, 1); /* elev 1 ceiling */ /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (306.9,267.4), (306.9,267.7), (248.9,267.7), (248.9,267.4); that ring is counter-clockwise seen from above (signed area +17.40) but polygons of the enclosure H1 (fixed=1, obstacle=0) must be clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H1P63V1 = add_vertex(H1P63, 306.9, 267.4);
H1P63V4 = add_vertex(H1P63, 248.9, 267.4);
H1P63V3 = add_vertex(H1P63, 248.9, 267.7);
H1P63V2 = add_vertex(H1P63, 306.9, 267.7);
H1P64 = add_pg(H1, 86.8, 0, 1); /* elev 2 ceiling */ /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (192.2,267.4), (192.2,267.7), (134.2,267.7), (134.2,267.4); that ring is counter-clockwise seen from above (signed area +17.40) but polygons of the enclosure H1 (fixed=1, obstacle=0) must be clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H1P64V1 = add_vertex(H1P64, 192.2, 267.4);
H1P64V4 = add_vertex(H1P64, 134.2, 267.4);
H1P64V3 = add_vertex(H1P64, 134.2, 267.7);
H1P64V2 = add_vertex(H1P64, 192.2, 267.7);
H1P33 = add_pg(H1, 84.0, 0, 1); /* stairwell door jam ceiling */
H1P33V1 = add_vertex(H1P33, 98.0, 100.0);
H1P33V2 = add_vertex(H1P33, 103.3, 100.0);
H1P33V3 = add_vertex(H1P33, 103.3, 64.3);
H1P33V4 = add_vertex(H1P33, 98.0, 64.3);
H1P34 = add_pg(H1, 144.0, 0, 1); /* rm 506 ceiling */
H1P34V1 = add_vertex(H1P34, -5.3, 203.3);
H1P34V2 = add_vertex(H1P34, -244.1, 203.3);
H1P34V3 = add_vertex(H1P34, -244.1, 309.4);
H1P34V4 = add_vertex(H1P34, -5.3, 309.4);
H1P35 = add_pg(H1, 144.0, 0, 1); /* rm 510 ceiling */
H1P35V1 = add_vertex(H1P35, -5.3, 677.5);
H1P35V2 = add_vertex(H1P35, -244.1, 677.5);
H1P35V3 = add_vertex(H1P35, -244.1, 783.6);
H1P35V4 = add_vertex(H1P35, -5.3, 783.6);
H1P36 = add_pg(H1, 144.0, 0, 1); /* rm 512 ceiling */
H1P36V1 = add_vertex(H1P36, -5.3, 789.7);
H1P36V2 = add_vertex(H1P36, -244.1, 789.7);
H1P36V3 = add_vertex(H1P36, -244.1, 895.8);
H1P36V4 = add_vertex(H1P36, -5.3, 895.8);
H1P37 = add_pg(H1, 144.0, 0, 1); /* rm 514 ceiling */
H1P37V1 = add_vertex(H1P37, -5.3, 901.3);
H1P37V2 = add_vertex(H1P37, -244.1, 901.3); /* RECONSTRUCTED: OCR showed add_ver( -> add_vertex(, because all polygon vertices are created by add_vertex */
H1P37V3 = add_vertex(H1P37, -244.1, 1007.4);
H1P37V4 = add_vertex(H1P37, -5.3, 1007.4);
H1P38 = add_pg(H1, 144.0, 0, 1); /* rm 516 ceiling */
H1P38V1 = add_vertex(H1P38, -5.3, 1013.5); /* RECONSTRUCTED: OCR showed "# d_vertex(" -> add_vertex(, because all polygon vertices are created by add_vertex */
H1P38V2 = add_vertex(H1P38, -244.1, 1013.5);
H1P38V3 = add_vertex(H1P38, -244.1, 1119.6);
H1P38V4 = add_vertex(H1P38, -5.3, 1119.6);
H1P39 = add_pg(H1, 144.0, 0, 1); /* rm 518 ceiling */
H1P39V1 = add_vertex(H1P39, -5.3, 1125.5);
H1P39V2 = add_vertex(H1P39, -244.1, 1125.5);
H1P39V3 = add_vertex(H1P39, -244.1, 1231.6);
H1P39V4 = add_vertex(H1P39, -5.3, 1231.6);
H1P40 = add_pg(H1, 144.0, 0, 1); /* rm 520 ceiling */
H1P40V1 = add_vertex(H1P40, -5.3, 1237.2);
H1P40V2 = add_vertex(H1P40, -244.1, 1237.2);
H1P40V3 = add_vertex(H1P40, -244.1, 1343.3);
H1P40V4 = add_vertex(H1P40, -5.3, 1343.3);
H1P41 = add_pg(H1, 144.0, 0, 1); /* rm 522R ceiling */ /* RECONSTRUCTED: OCR showed "144 0" -> 144.0, because every room ceiling H1P34..H1P62 (except the fountain) is at Z 144.0 */
H1P41V1 = add_vertex(H1P41, -5.3, 1393.4);
H1P41V2 = add_vertex(H1P41, -244.1, 1393.4);
H1P41V3 = add_vertex(H1P41, -244.1, 1479.9); /* CORRECTED: thesis printed (-244.1, 1499.5); room 522R overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1479.9 leaving a 6.1 in wall (far wall of room 522R, FD1 begins at y = 1486.0; the jamb side V16e-V16f (x = -5.3) now ends at y = 1479.9, before the FD1 jamb at y = 1488.0) */
H1P41V4 = add_vertex(H1P41, -5.3, 1479.9); /* CORRECTED: thesis printed (-5.3, 1499.5); room 522R overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1479.9 leaving a 6.1 in wall (far wall of room 522R, FD1 begins at y = 1486.0; the jamb side V16e-V16f (x = -5.3) now ends at y = 1479.9, before the FD1 jamb at y = 1488.0) */
H1P42 = add_pg(H1, 144.0, 0, 1); /* FD1 ceiling */
H1P42V1 = add_vertex(H1P42, -5.5, 1486.0);
H1P42V2 = add_vertex(H1P42, -50.0, 1486.0);
H1P42V3 = add_vertex(H1P42, -50.0, 1562.0);
H1P42V4 = add_vertex(H1P42, -5.5, 1562.0);
H1P43 = add_pg(H1, 144.0, 0, 1); /* rm 524 ceiling */
H1P43V1 = add_vertex(H1P43, -5.3, 1568.1); /* CORRECTED: thesis printed (-5.3, 1547.1); room 524 overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1568.1 leaving a 6.1 in wall (near wall of room 524, FD1 ends at y = 1562.0; the jamb side V20a-V20b (x = -5.3) now ends at y = 1568.1, after the FD1 jamb at y = 1560.0) */
H1P43V2 = add_vertex(H1P43, -244.1, 1568.1); /* CORRECTED: thesis printed (-244.1, 1547.1); room 524 overlapped the fire-door alcove FD1 (the thesis's room outlines are approximate); wall moved to y = 1568.1 leaving a 6.1 in wall (near wall of room 524, FD1 ends at y = 1562.0; the jamb side V20a-V20b (x = -5.3) now ends at y = 1568.1, after the FD1 jamb at y = 1560.0) */
H1P43V3 = add_vertex(H1P43, -244.1, 1644.3); /* CORRECTED: thesis printed (-244.1, 1653.2); room 524 overlapped the water cooler alcove (the thesis's room outlines are approximate); wall moved to y = 1644.3 leaving a 6.1 in wall (far wall of room 524, the alcove begins at y = 1650.4; the jamb side V20e-V20f (x = -5.3) now ends at y = 1644.3) */
H1P43V4 = add_vertex(H1P43, -5.3, 1644.3); /* CORRECTED: thesis printed (-5.3, 1653.2); room 524 overlapped the water cooler alcove (the thesis's room outlines are approximate); wall moved to y = 1644.3 leaving a 6.1 in wall (far wall of room 524, the alcove begins at y = 1650.4; the jamb side V20e-V20f (x = -5.3) now ends at y = 1644.3) */
H1P44 = add_pg(H1, 84.0, 0, 1); /* water fountain ceiling */
H1P44V1 = add_vertex(H1P44, 0.0, 1650.4);
H1P44V2 = add_vertex(H1P44, -30.0, 1650.4);
H1P44V3 = add_vertex(H1P44, -30.0, 1684.5);
H1P44V4 = add_vertex(H1P44, 0.0, 1684.5);
H1P45 = add_pg(H1, 144.0, 0, 1); /* rm 526R ceiling */
H1P45V1 = add_vertex(H1P45, -5.3, 1718.3);
H1P45V2 = add_vertex(H1P45, -244.1, 1718.3);
H1P45V3 = add_vertex(H1P45, -244.1, 1790.0);
H1P45V4 = add_vertex(H1P45, -5.3, 1790.0);
H1P46 = add_pg(H1, 144.0, 0, 1); /* rm 528A ceiling */
H1P46V1 = add_vertex(H1P46, -5.3, 1800.2);
H1P46V2 = add_vertex(H1P46, -244.1, 1800.2);
H1P46V3 = add_vertex(H1P46, -244.1, 1875.0);
H1P46V4 = add_vertex(H1P46, -5.3, 1875.0);
H1P47 = add_pg(H1, 144.0, 0, 1); /* rm 528B ceiling */
H1P47V1 = add_vertex(H1P47, -5.3, 1882.9);
H1P47V2 = add_vertex(H1P47, -244.1, 1882.9);
H1P47V3 = add_vertex(H1P47, -244.1, 1989.0);
H1P47V4 = add_vertex(H1P47, -5.3, 1989.0);
H1P48 = add_pg(H1, 144.0, 0, 1); /* rm 530A ceiling */
H1P48V1 = add_vertex(H1P48, -5.3, 1994.2);
H1P48V2 = add_vertex(H1P48, -244.1, 1994.2);
H1P48V3 = add_vertex(H1P48, -244.1, 2100.3);
H1P48V4 = add_vertex(H1P48, -5.3, 2100.3);
H1P49 = add_pg(H1, 144.0, 0, 1); /* rm 530B ceiling */
H1P49V1 = add_vertex(H1P49, -5.3, 2158.8);
H1P49V2 = add_vertex(H1P49, -244.1, 2158.8);
H1P49V3 = add_vertex(H1P49, -244.1, 2250.0);
H1P49V4 = add_vertex(H1P49, -5.3, 2250.0);
H1P50 = add_pg(H1, 144.0, 0, 1); /* rm 530C ceiling */
H1P50V1 = add_vertex(H1P50, -5.3, 2251.0);
H1P50V2 = add_vertex(H1P50, -244.1, 2251.0);
H1P50V3 = add_vertex(H1P50, -244.1, 2350.0);
H1P50V4 = add_vertex(H1P50, -5.3, 2350.0); /* RECONSTRUCTED: OCR showed "H1P50.-5.3" -> "H1P50, -5.3", because the floor vertex H1P1V34e is (-5.3, 2350.0) and is joined to H1P50V4 */
/* following ceilings are incorrect based on 35* to either side of door */
H1P51 = add_pg(H1, 144.0, 0, 1); /* rm 421 ceiling */ /* RECONSTRUCTED: OCR showed add_pg(L1, ...) -> add_pg(H1, ...), because there is no L1 and every room ceiling belongs to the hallway polyhedron H1 */
H1P51V1 = add_vertex(H1P51, 103.3, 2206.6);
H1P51V2 = add_vertex(H1P51, 342.1, 2206.6);
H1P51V3 = add_vertex(H1P51, 342.1, 2099.5);
H1P51V4 = add_vertex(H1P51, 103.3, 2099.5);
H1P52 = add_pg(H1, 144.0, 0, 1); /* rm 531 ceiling */
H1P52V1 = add_vertex(H1P52, 103.3, 1972.7);
H1P52V2 = add_vertex(H1P52, 342.1, 1972.7);
H1P52V3 = add_vertex(H1P52, 342.1, 1865.6);
H1P52V4 = add_vertex(H1P52, 103.3, 1865.6);
H1P53 = add_pg(H1, 144.0, 0, 1); /* rm 529 ceiling */
H1P53V1 = add_vertex(H1P53, 103.3, 1779.5);
H1P53V2 = add_vertex(H1P53, 342.1, 1779.5);
H1P53V3 = add_vertex(H1P53, 342.1, 1672.4);
H1P53V4 = add_vertex(H1P53, 103.3, 1672.4);
H1P54 = add_pg(H1, 144.0, 0, 1); /* rm 527 ceiling */
H1P54V1 = add_vertex(H1P54, 103.3, 1557.4);
H1P54V2 = add_vertex(H1P54, 342.1, 1557.4);
H1P54V3 = add_vertex(H1P54, 342.1, 1450.3);
H1P54V4 = add_vertex(H1P54, 103.3, 1450.3);
H1P55 = add_pg(H1, 144.0, 0, 1); /* rm 525 ceiling */
H1P55V1 = add_vertex(H1P55, 103.3, 1377.7);
H1P55V2 = add_vertex(H1P55, 342.1, 1377.7);
H1P55V3 = add_vertex(H1P55, 342.1, 1270.6);
H1P55V4 = add_vertex(H1P55, 103.3, 1270.6);
H1P56 = add_pg(H1, 144.0, 0, 1); /* rm 523 ceiling */
H1P56V1 = add_vertex(H1P56, 103.3, 1153.8);
H1P56V2 = add_vertex(H1P56, 342.1, 1153.8);
H1P56V3 = add_vertex(H1P56, 342.1, 1046.7);
H1P56V4 = add_vertex(H1P56, 103.3, 1046.7);
H1P57 = add_pg(H1, 144.0, 0, 1); /* rm 521 ceiling */
H1P57V1 = add_vertex(H1P57, 103.3, 831.1); /* RECONSTRUCTED: OCR showed "8(degree sign)1.1" -> 831.1, because the floor vertex H1P1V50b is (103.3, 831.1), is joined to H1P57V1, and H1P57V2 is (342.1, 831.1) */
H1P57V2 = add_vertex(H1P57, 342.1, 831.1);
H1P57V3 = add_vertex(H1P57, 342.1, 724.0);
H1P57V4 = add_vertex(H1P57, 103.3, 724.0);
H1P58 = add_pg(H1, 144.0, 0, 1); /* rm 519 ceiling */
H1P58V1 = add_vertex(H1P58, 103.3, 599.5);
H1P58V2 = add_vertex(H1P58, 342.1, 599.5);
H1P58V3 = add_vertex(H1P58, 342.1, 492.4);
H1P58V4 = add_vertex(H1P58, 103.3, 492.4);
H1P59 = add_pg(H1, 144.0, 0, 1); /* rm ? ceiling */
H1P59V1 = add_vertex(H1P59, 221.7, 419.2);
H1P59V2 = add_vertex(H1P59, 221.7, 486.3); /* CORRECTED: thesis printed (221.7, 500.0); room ? overlapped room 519 (the thesis's room outlines are approximate); wall moved to y = 486.3 leaving a 6.1 in wall (far wall of room ?, room 519 begins at y = 492.4; both are rooms and either wall would move 13.7 in; trimming room ? takes 13.7 x 78.3 in of floor, trimming room 519 (near wall to y = 506.1) would take 13.7 x 238.8 in, so room ? is trimmed) */
H1P59V3 = add_vertex(H1P59, 300.0, 486.3); /* CORRECTED: thesis printed (300.0, 500.0); room ? overlapped room 519 (the thesis's room outlines are approximate); wall moved to y = 486.3 leaving a 6.1 in wall (far wall of room ?, room 519 begins at y = 492.4; both are rooms and either wall would move 13.7 in; trimming room ? takes 13.7 x 78.3 in of floor, trimming room 519 (near wall to y = 506.1) would take 13.7 x 238.8 in, so room ? is trimmed) */
H1P59V4 = add_vertex(H1P59, 300.0, 419.2);
H1P60 = add_pg(H1, 144.0, 0, 1); /* office ceiling */
H1P60V1 = add_vertex(H1P60, 342.8, 600.0);
H1P60V2 = add_vertex(H1P60, 449.9, 600.0);
H1P60V3 = add_vertex(H1P60, 449.9, 330.0);
H1P60V4 = add_vertex(H1P60, 342.8, 330.0);
/* rm 511 ceiling */
H1P61 = add_pg(H1, 144.0, 0, 1);
H1P61V1 = add_vertex(H1P61, 342.8, 315.0);
H1P61V2 = add_vertex(H1P61, 449.9, 315.0);
H1P61V3 = add_vertex(H1P61, 449.9, 0.0);
H1P61V4 = add_vertex(H1P61, 342.8, 0.0);
H1P62 = add_pg(H1, 144.0, 0, 1); /* rm stairwell ceiling */
H1P62V1 = add_vertex(H1P62, 103.3, 125.0);
H1P62V2 = add_vertex(H1P62, 150.0, 125.0);
H1P62V3 = add_vertex(H1P62, 150.0, 40.0);
H1P62V4 = add_vertex(H1P62, 103.3, 40.0);
/* Don't forget to add the ceiling associations or else we can't tell how high each section of the hallway is */
add_ceiling(H1P1, H1P2);
add_ceiling(H1P1, H1P3);
add_ceiling(H1P1, H1P4);
add_ceiling(H1P1, H1P5);
add_ceiling(H1P1, H1P6);
add_ceiling(H1P1, H1P7);
add_ceiling(H1P1, H1P8);
add_ceiling(H1P1, H1P9);
add_ceiling(H1P1, H1P10);
add_ceiling(H1P1, H1P11);
add_ceiling(H1P1, H1P12);
add_ceiling(H1P1, H1P13);
add_ceiling(H1P1, H1P14);
add_ceiling(H1P1, H1P15);
add_ceiling(H1P1, H1P16);
add_ceiling(H1P1, H1P17);
add_ceiling(H1P1, H1P18);
add_ceiling(H1P1, H1P19);
add_ceiling(H1P1, H1P20);
add_ceiling(H1P1, H1P21);
add_ceiling(H1P1, H1P22);
add_ceiling(H1P1, H1P23);
add_ceiling(H1P1, H1P24);
add_ceiling(H1P1, H1P25);
add_ceiling(H1P1, H1P26);
add_ceiling(H1P1, H1P27);
add_ceiling(H1P1, H1P28);
add_ceiling(H1P1, H1P29);
add_ceiling(H1P1, H1P30);
add_ceiling(H1P1, H1P31);
add_ceiling(H1P1, H1P32);
add_ceiling(H1P1, H1P33);
add_ceiling(H1P1, H1P34);
add_ceiling(H1P1, H1P35);
add_ceiling(H1P1, H1P36);
add_ceiling(H1P1, H1P37);
add_ceiling(H1P1, H1P38);
add_ceiling(H1P1, H1P39);
add_ceiling(H1P1, H1P40);
add_ceiling(H1P1, H1P41);
add_ceiling(H1P1, H1P42);
add_ceiling(H1P1, H1P43);
add_ceiling(H1P1, H1P44);
add_ceiling(H1P1, H1P45);
add_ceiling(H1P1, H1P46);
add_ceiling(H1P1, H1P47);
add_ceiling(H1P1, H1P48);
add_ceiling(H1P1, H1P49);
add_ceiling(H1P1, H1P50);
add_ceiling(H1P1, H1P51);
add_ceiling(H1P1, H1P52);
add_ceiling(H1P1, H1P53);
add_ceiling(H1P1, H1P54);
add_ceiling(H1P1, H1P55);
add_ceiling(H1P1, H1P56);
add_ceiling(H1P1, H1P57);
add_ceiling(H1P1, H1P58);
add_ceiling(H1P1, H1P59);
add_ceiling(H1P1, H1P60);
add_ceiling(H1P1, H1P61);
add_ceiling(H1P1, H1P62);
add_ceiling(H1P1, H1P63);
add_ceiling(H1P1, H1P64);
/* Vertical edges must alway be explicitly added */
add_edge(H1P1V1, H1P2V1);
/* link up vert edges of room 506 */
add_edge(H1P1V2, H1P4V1);
add_edge(H1P1V2a, H1P4V2);
add_edge(H1P1V2b, H1P34V1);
add_edge(H1P1V2c, H1P34V2);
add_edge(H1P1V2d, H1P34V3);
add_edge(H1P1V2e, H1P34V4);
add_edge(H1P1V2f, H1P4V3);
add_edge(H1P1V3, H1P4V4);
/* link up vert edges of room 510 */
add_edge(H1P1V4, H1P5V1); /* RECONSTRUCTED: OCR text has no add_edge for H1P1V4 (the OCR page shows only the room 510 comment in that row) -> add_edge(H1P1V4, H1P5V1), because every door/room opening links its first floor vertex to V1 of its door jam ceiling (compare add_edge(H1P1V2, H1P4V1), add_edge(H1P1V10, H1P8V1)) and H1P5V1 repeats H1P1V4 */
add_edge(H1P1V4a, H1P5V2);
add_edge(H1P1V4b, H1P35V1);
add_edge(H1P1V4c, H1P35V2);
add_edge(H1P1V4d, H1P35V3);
add_edge(H1P1V4e, H1P35V4);
add_edge(H1P1V4f, H1P5V3);
add_edge(H1P1V5, H1P5V4);
/* link up vert edges of room 512 */
add_edge(H1P1V6, H1P6V1); /* RECONSTRUCTED: OCR text has no add_edge for H1P1V6 (the OCR page shows only the room 512 comment in that row) -> add_edge(H1P1V6, H1P6V1), because every door/room opening links its first floor vertex to V1 of its door jam ceiling (compare add_edge(H1P1V2, H1P4V1), add_edge(H1P1V10, H1P8V1)) and H1P6V1 repeats H1P1V6 */
add_edge(H1P1V6a, H1P6V2);
add_edge(H1P1V6b, H1P36V1);
add_edge(H1P1V6c, H1P36V2);
add_edge(H1P1V6d, H1P36V3);
add_edge(H1P1V6e, H1P36V4);
add_edge(H1P1V6f, H1P6V3);
add_edge(H1P1V7, H1P6V4);
/* link up vert edges of room 514 */
add_edge(H1P1V8, H1P7V1); /* RECONSTRUCTED: OCR text has no add_edge for H1P1V8 (the OCR page shows only the room 514 comment in that row) -> add_edge(H1P1V8, H1P7V1), because every door/room opening links its first floor vertex to V1 of its door jam ceiling (compare add_edge(H1P1V2, H1P4V1), add_edge(H1P1V10, H1P8V1)) and H1P7V1 repeats H1P1V8 */
add_edge(H1P1V8a, H1P7V2);
add_edge(H1P1V8b, H1P37V1);
add_edge(H1P1V8c, H1P37V2);
add_edge(H1P1V8d, H1P37V3);
add_edge(H1P1V8e, H1P37V4);
add_edge(H1P1V8f, H1P7V3);
add_edge(H1P1V9, H1P7V4);
/* link up vert edges of room 516 */
add_edge(H1P1V10, H1P8V1);
add_edge(H1P1V10a, H1P8V2); /* RECONSTRUCTED: OCR put a second, garbled copy of the room 516 comment (/"TINK up vert edges of room 516"/) in front of this statement -> dropped, because the same comment is already printed once just above */
add_edge(H1P1V10b, H1P38V1);
add_edge(H1P1V10c, H1P38V2); /* RECONSTRUCTED: OCR showed H1P1V10C -> H1P1V10c, because the vertex is declared as H1P1V10c (suffixes are lower case) */
/* CORRECTED: thesis printed add_edge(H1P1V10C,H1P38V2) a second time, immediately after the first; a second add_edge on the same lower vertex H1P1V10c is a doubled vertical edge (2d+.h add_edge only prints a warning and ignores it, and the doubling may also come from the OCR, which doubled the room 516 comment in the same place); changed to: the duplicate removed */
add_edge(H1P1V10d, H1P38V3); /* RECONSTRUCTED: OCR showed H1P1V100 -> H1P1V10d, because the edge list follows the vertex list 10a..10f and H1P38V3 (-244.1, 1119.6) repeats H1P1V10d */
add_edge(H1P1V10e, H1P38V4); /* RECONSTRUCTED: OCR showed add_erige -> add_edge, because the statement links lower vertex H1P1V10e to upper vertex H1P38V4 */
add_edge(H1P1V10f, H1P8V3);
add_edge(H1P1V11, H1P8V4);
add_edge(H1P1V12, H1P9V1); /* link up vert edges of room 518 */
add_edge(H1P1V12a, H1P9V2);
add_edge(H1P1V12b, H1P39V1);
add_edge(H1P1V12c, H1P39V2);
add_edge(H1P1V12d, H1P39V3);
add_edge(H1P1V12e, H1P39V4);
add_edge(H1P1V12f, H1P9V3);
add_edge(H1P1V13, H1P9V4);
add_edge(H1P1V14, H1P10V1); /* link up vert edges of room 520 */
add_edge(H1P1V14a, H1P10V2);
add_edge(H1P1V14b, H1P40V1);
add_edge(H1P1V14c, H1P40V2);
add_edge(H1P1V14d, H1P40V3);
add_edge(H1P1V14e, H1P40V4);
add_edge(H1P1V14f, H1P10V3);
add_edge(H1P1V15, H1P10V4);
add_edge(H1P1V16, H1P11V1); /* link up vert edges of room 522R */
add_edge(H1P1V16a, H1P11V2);
add_edge(H1P1V16b, H1P41V1);
add_edge(H1P1V16c, H1P41V2);
add_edge(H1P1V16d, H1P41V3);
add_edge(H1P1V16e, H1P41V4);
add_edge(H1P1V16f, H1P11V3);
add_edge(H1P1V17, H1P11V4);
add_edge(H1P1V18, H1P12V1); /* link up vert edges of room FD1 */
add_edge(H1P1V18a, H1P12V2);
add_edge(H1P1V18b, H1P42V1);
add_edge(H1P1V18c, H1P42V2);
add_edge(H1P1V18d, H1P42V3);
add_edge(H1P1V18e, H1P42V4);
add_edge(H1P1V18f, H1P12V3);
add_edge(H1P1V19, H1P12V4);
add_edge(H1P1V20, H1P13V1); /* link up vert edges of room 524 */
add_edge(H1P1V20a, H1P13V2);
add_edge(H1P1V20b, H1P43V1);
add_edge(H1P1V20c, H1P43V2);
add_edge(H1P1V20d, H1P43V3);
add_edge(H1P1V20e, H1P43V4);
add_edge(H1P1V20f, H1P13V3);
add_edge(H1P1V21, H1P13V4);
/* link up vert edges of water fountain */
add_edge(H1P1V22, H1P44V1);
add_edge(H1P1V22a, H1P44V2);
add_edge(H1P1V22b, H1P44V3);
add_edge(H1P1V23, H1P44V4);
add_edge(H1P1V24, H1P14V1); /* link up vert edges of room 526R */
add_edge(H1P1V24a, H1P14V2);
add_edge(H1P1V24b, H1P45V1);
add_edge(H1P1V24c, H1P45V2);
add_edge(H1P1V24d, H1P45V3);
add_edge(H1P1V24e, H1P45V4);
add_edge(H1P1V24f, H1P14V3);
add_edge(H1P1V25, H1P14V4);
add_edge(H1P1V26, H1P15V1); /* link up vert edges of room 528A */
add_edge(H1P1V26a, H1P15V2);
add_edge(H1P1V26b, H1P46V1);
add_edge(H1P1V26c, H1P46V2);
add_edge(H1P1V26d, H1P46V3);
add_edge(H1P1V26e, H1P46V4);
add_edge(H1P1V26f, H1P15V3);
add_edge(H1P1V27, H1P15V4);
add_edge(H1P1V28, H1P16V1); /* link up vert edges of room 528B */
add_edge(H1P1V28a, H1P16V2);
add_edge(H1P1V28b, H1P47V1);
add_edge(H1P1V28c, H1P47V2);
add_edge(H1P1V28d, H1P47V3);
add_edge(H1P1V28e, H1P47V4);
add_edge(H1P1V28f, H1P16V3);
add_edge(H1P1V29, H1P16V4);
add_edge(H1P1V30, H1P17V1); /* link up vert edges of room 530A */
add_edge(H1P1V30a, H1P17V2);
add_edge(H1P1V30b, H1P48V1);
add_edge(H1P1V30c, H1P48V2);
add_edge(H1P1V30d, H1P48V3);
add_edge(H1P1V30e, H1P48V4);
add_edge(H1P1V30f, H1P17V3);
add_edge(H1P1V31, H1P17V4);
add_edge(H1P1V32, H1P18V1); /* link up vert edges of room 530B */
add_edge(H1P1V32a, H1P18V2);
add_edge(H1P1V32b, H1P49V1);
add_edge(H1P1V32c, H1P49V2);
add_edge(H1P1V32d, H1P49V3);
add_edge(H1P1V32e, H1P49V4);
add_edge(H1P1V32f, H1P18V3);
add_edge(H1P1V33, H1P18V4);
add_edge(H1P1V34, H1P19V1); /* link up vert edges of room 530C */
add_edge(H1P1V34a, H1P19V2);
add_edge(H1P1V34b, H1P50V1);
add_edge(H1P1V34c, H1P50V2);
add_edge(H1P1V34d, H1P50V3);
add_edge(H1P1V34e, H1P50V4);
add_edge(H1P1V34f, H1P19V3);
add_edge(H1P1V35, H1P19V4);
add_edge(H1P1V36, H1P2V2); /* corner */
add_edge(H1P1V37, H1P2V3); /* corner */
add_edge(H1P1V38, H1P20V1); /* link up vert edges of room 421 */
add_edge(H1P1V38a, H1P20V2); /* RECONSTRUCTED: OCR showed ada_edge -> add_edge, because the statement links lower vertex H1P1V38a to upper vertex H1P20V2 */
add_edge(H1P1V38b, H1P51V1);
add_edge(H1P1V38c, H1P51V2);
add_edge(H1P1V38d, H1P51V3);
add_edge(H1P1V38e, H1P51V4);
add_edge(H1P1V38f, H1P20V3);
add_edge(H1P1V39, H1P20V4);
add_edge(H1P1V40, H1P21V1); /* link up vert edges of room 531 */
add_edge(H1P1V40a, H1P21V2);
add_edge(H1P1V40b, H1P52V1);
add_edge(H1P1V40c, H1P52V2);
add_edge(H1P1V40d, H1P52V3);
add_edge(H1P1V40e, H1P52V4);
add_edge(H1P1V40f, H1P21V3);
add_edge(H1P1V41, H1P21V4);
add_edge(H1P1V42, H1P22V1); /* link up vert edges of room 529 */
add_edge(H1P1V42a, H1P22V2);
add_edge(H1P1V42b, H1P53V1);
add_edge(H1P1V42c, H1P53V2);
add_edge(H1P1V42d, H1P53V3);
add_edge(H1P1V42e, H1P53V4);
add_edge(H1P1V42f, H1P22V3);
add_edge(H1P1V43, H1P22V4);
add_edge(H1P1V44, H1P23V1); /* link up vert edges of room 527 */
add_edge(H1P1V44a, H1P23V2);
add_edge(H1P1V44b, H1P54V1);
add_edge(H1P1V44c, H1P54V2);
add_edge(H1P1V44d, H1P54V3);
add_edge(H1P1V44e, H1P54V4);
add_edge(H1P1V44f, H1P23V3);
add_edge(H1P1V45, H1P23V4);
add_edge(H1P1V46, H1P24V1); /* link up vert edges of room 525 */
add_edge(H1P1V46a, H1P24V2);
add_edge(H1P1V46b, H1P55V1);
add_edge(H1P1V46c, H1P55V2);
add_edge(H1P1V46d, H1P55V3);
add_edge(H1P1V46e, H1P55V4);
add_edge(H1P1V46f, H1P24V3);
add_edge(H1P1V47, H1P24V4);
add_edge(H1P1V48, H1P25V1); /* link up vert edges of room 523 */
add_edge(H1P1V48a, H1P25V2);
add_edge(H1P1V48b, H1P56V1);
add_edge(H1P1V48c, H1P56V2);
add_edge(H1P1V48d, H1P56V3);
add_edge(H1P1V48e, H1P56V4);
add_edge(H1P1V48f, H1P25V3);
add_edge(H1P1V49, H1P25V4);
add_edge(H1P1V50, H1P26V1); /* link up vert edges of room 521 */
add_edge(H1P1V50a, H1P26V2);
add_edge(H1P1V50b, H1P57V1);
add_edge(H1P1V50c, H1P57V2);
add_edge(H1P1V50d, H1P57V3);
add_edge(H1P1V50e, H1P57V4);
add_edge(H1P1V50f, H1P26V3);
add_edge(H1P1V51, H1P26V4);
add_edge(H1P1V52, H1P27V1); /* link up vert edges of room 519 */
add_edge(H1P1V52a, H1P27V2);
add_edge(H1P1V52b, H1P58V1);
add_edge(H1P1V52c, H1P58V2);
add_edge(H1P1V52d, H1P58V3);
add_edge(H1P1V52e, H1P58V4);
add_edge(H1P1V52f, H1P27V3);
add_edge(H1P1V53, H1P27V4);
add_edge(H1P1V54, H1P3V2); /* corner */
add_edge(H1P1V55, H1P28V1); /* link up vert edges of room ? */
add_edge(H1P1V55a, H1P28V2);
add_edge(H1P1V55b, H1P59V1);
add_edge(H1P1V55c, H1P59V2);
add_edge(H1P1V55d, H1P59V3);
add_edge(H1P1V55e, H1P59V4);
add_edge(H1P1V55f, H1P28V3);
add_edge(H1P1V56, H1P28V4);
add_edge(H1P1V57, H1P3V3); /* corner */
add_edge(H1P1V58, H1P29V1); /* link up vert edges of office 515 */
add_edge(H1P1V58a, H1P29V2);
add_edge(H1P1V58b, H1P60V1);
add_edge(H1P1V58c, H1P60V2);
add_edge(H1P1V58d, H1P60V3);
add_edge(H1P1V58e, H1P60V4);
add_edge(H1P1V58f, H1P29V3);
add_edge(H1P1V59, H1P29V4);
add_edge(H1P1V60, H1P30V1); /* link up vert edges of room 511 */
add_edge(H1P1V60a, H1P30V2);
add_edge(H1P1V60b, H1P61V1);
add_edge(H1P1V60c, H1P61V2);
add_edge(H1P1V60d, H1P61V3);
add_edge(H1P1V60e, H1P61V4);
add_edge(H1P1V60f, H1P30V3);
add_edge(H1P1V61, H1P30V4);
add_edge(H1P1V62, H1P3V4); /* corner */
/* link up vert edges of room elev 1 */
add_edge(H1P1V63, H1P63V1);
add_edge(H1P1V63a, H1P63V2);
add_edge(H1P1V63b, H1P31V1);
add_edge(H1P1V63c, H1P31V2);
add_edge(H1P1V63d, H1P31V3);
add_edge(H1P1V63e, H1P31V4);
add_edge(H1P1V63f, H1P31V5);
add_edge(H1P1V63g, H1P63V3);
add_edge(H1P1V64, H1P63V4);
add_edge(H1P1V65, H1P64V1); /* link up vert edges of room elev 2 */
add_edge(H1P1V65a, H1P64V2);
add_edge(H1P1V65b, H1P32V1);
add_edge(H1P1V65c, H1P32V2);
add_edge(H1P1V65d, H1P32V3);
add_edge(H1P1V65e, H1P32V4);
add_edge(H1P1V65f, H1P32V5);
add_edge(H1P1V65g, H1P64V3);
add_edge(H1P1V66, H1P64V4);
add_edge(H1P1V67, H1P3V1); /* corner */
/* link up vert edges of stairwell */
add_edge(H1P1V68, H1P33V1);
add_edge(H1P1V68a, H1P33V2);
add_edge(H1P1V68b, H1P62V1);
add_edge(H1P1V68c, H1P62V2);
add_edge(H1P1V68d, H1P62V3);
add_edge(H1P1V68e, H1P62V4);
add_edge(H1P1V68f, H1P33V3);
add_edge(H1P1V69, H1P33V4);
add_edge(H1P1V70, H1P2V4); /* corner */
/* Now define the different classes of doors and put instances inside the door jams */
add_instance("hallway", 7, H1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
H2 = add_ph("office_door", 11, W, 0, 1); /* RECONSTRUCTED: OCR showed *office_door* -> "office_door", because the name is a C string literal (LEN 11 matches) */
H2P1 = add_pg(H2, 0.0, 1, 1);
H2P1V1 = add_vertex(H2P1, 0.0, 0.0);
H2P1V2 = add_vertex(H2P1, 1.75, 0.0);
H2P1V3 = add_vertex(H2P1, 1.75, 35.5);
H2P1V4 = add_vertex(H2P1, 0.0, 35.5);
H2P2 = add_pg(H2, 83.5, 0, 1);
H2P2V1 = add_vertex(H2P2, 0.0, 0.0);
H2P2V2 = add_vertex(H2P2, 1.75, 0.0);
H2P2V3 = add_vertex(H2P2, 1.75, 35.5);
H2P2V4 = add_vertex(H2P2, 0.0, 35.5);
add_edge(H2P1V1, H2P2V1); /* link up vert edges of door */
add_edge(H2P1V2, H2P2V2);
add_edge(H2P1V3, H2P2V3);
add_edge(H2P1V4, H2P2V4);
add_ceiling(H2P1, H2P2);
add_instance("door506", 7, H2, -5.3, 239.6, 0.2, 0.0, 0.0, 0.0);
add_instance("door510", 7, H2, -5.3, 713.8, 0.2, 0.0, 0.0, 0.0);
add_instance("door512", 7, H2, -5.3, 861.5, 0.2, 0.0, 35.5, 0.0);
add_instance("door514", 7, H2, -5.3, 937.6, 0.2, 0.0, 0.0, 0.0);
add_instance("door516", 7, H2, -5.3, 1085.3, 0.2, 0.0, 35.5, 0.0); /* RECONSTRUCTED: OCR showed *door516* -> "door516", because the name is a C string literal (LEN 7 matches) */
add_instance("door518", 7, H2, -5.3, 1161.8, 0.2, 0.0, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *door518* -> "door518", because the name is a C string literal (LEN 7 matches) */
add_instance("door520", 7, H2, -5.3, 1309.0, 0.2, 0.0, 35.5, 0.0);
add_instance("door524", 7, H2, -5.3, 1618.9, 0.2, 0.0, 35.5, 0.0); /* RECONSTRUCTED: OCR showed *door524* -> "door524", because the name is a C string literal (LEN 7 matches) */
add_instance("door528A", 8, H2, -5.3, 1836.5, 0.2, 0.0, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *door528A* -> "door528A", because the name is a C string literal (LEN 8 matches) */
add_instance("door528B", 8, H2, -5.3, 1919.2, 0.2, 0.0, 0.0, 0.0);
add_instance("door530A", 8, H2, -5.3, 2030.5, 0.2, 0.0, 0.0, 0.0);
add_instance("door530B", 8, H2, -5.3, 2230.7, 0.2, 0.0, 35.5, 0.0);
add_instance("door530C", 8, H2, -5.3, 2253.9, 0.2, 0.0, 0.0, 0.0); /* RECONSTRUCTED: OCR showed =door530C= -> "door530C", because the name is a C string literal (LEN 8 matches) */
add_instance("door421", 7, H2, 103.3, 2136.3, 0.2, 1.75, 0.0, 0.0);
add_instance("door525", 7, H2, 103.3, 1342.6, 0.2, 1.75, 35.5, 0.0);
add_instance("door523", 7, H2, 103.3, 1118.7, 0.2, 1.75, 35.5, 0.0); /* RECONSTRUCTED: OCR showed *door523* -> "door523", because the name is a C string literal (LEN 7 matches) */
add_instance("door521", 7, H2, 103.3, 796.0, 0.2, 1.75, 35.5, 0.0);
add_instance("door519", 7, H2, 103.3, 564.4, 0.2, 1.75, 35.5, 0.0);
add_instance("door?", 5, H2, 293.8, 415.65, 0.2, 0.0, 35.5, 90.0);
add_instance("door511", 7, H2, 342.8, 310.1, 0.2, 1.75, 35.5, 0.0); /* RECONSTRUCTED: OCR showed *door511* -> "door511", because the name is a C string literal (LEN 7 matches) */
add_instance("doorstairs", 10, H2, 103.3, 64.4, 0.2, 1.75, 0.0, 0.0);
H3 = add_ph("fire_door", 9, W, 0, 1);
H3P1 = add_pg(H3, 0.0, 1, 1);
H3P1V1 = add_vertex(H3P1, 0.0, 0.0);
H3P1V2 = add_vertex(H3P1, 1.75, 0.0);
H3P1V3 = add_vertex(H3P1, 1.75, 35.6);
H3P1V4 = add_vertex(H3P1, 0.0, 35.6);
H3P2 = add_pg(H3, 82.9, 0, 1);
H3P2V1 = add_vertex(H3P2, 0.0, 0.0);
H3P2V2 = add_vertex(H3P2, 1.75, 0.0);
H3P2V3 = add_vertex(H3P2, 1.75, 35.6);
H3P2V4 = add_vertex(H3P2, 0.0, 35.6);
add_edge(H3P1V1, H3P2V1); /* link up vert edges of door */
add_edge(H3P1V2, H3P2V2);
add_edge(H3P1V3, H3P2V3);
add_edge(H3P1V4, H3P2V4);
add_ceiling(H3P1, H3P2);
add_instance("1st_fire_door1", 14, H3, -5.5, 1488.3, 0.2, 0.0, 0.0, 0.0); /* CORRECTED: thesis printed LEN 13 for "1st_fire_door1"; the name has 14 characters and LEN must equal its length (2d+.h copies NAME[0..LEN], so 13 drops the terminating NUL); changed to 14 */
add_instance("1st_fire_door2", 14, H3, -5.5, 1559.7, 0.2, 0.0, 35.6, 0.0); /* CORRECTED: thesis printed LEN 13 for "1st_fire_door2"; the name has 14 characters and LEN must equal its length (2d+.h copies NAME[0..LEN], so 13 drops the terminating NUL); changed to 14 */
H4 = add_ph("restroom_door", 13, W, 0, 1);
H4P1 = add_pg(H4, 0.0, 1, 1);
H4P1V1 = add_vertex(H4P1, 0.0, 0.0);
H4P1V2 = add_vertex(H4P1, 1.75, 0.0);
H4P1V3 = add_vertex(H4P1, 1.75, 31.5);
H4P1V4 = add_vertex(H4P1, 0.0, 31.5);
H4P2 = add_pg(H4, 83.25, 0, 1);
H4P2V1 = add_vertex(H4P2, 0.0, 0.0);
H4P2V2 = add_vertex(H4P2, 1.75, 0.0);
H4P2V3 = add_vertex(H4P2, 1.75, 31.5);
H4P2V4 = add_vertex(H4P2, 0.0, 31.5);
add_edge(H4P1V1, H4P2V1);
add_edge(H4P1V2, H4P2V2);
add_edge(H4P1V3, H4P2V3);
add_edge(H4P1V4, H4P2V4);
add_ceiling(H4P1, H4P2);
add_instance("door522R", 8, H4, -5.3, 1461.0, 0.2, 0.0, 31.5, 0.0);
add_instance("door526R", 8, H4, -5.3, 1785.9, 0.2, 0.0, 31.5, 0.0);
H5 = add_ph("double_door", 11, W, 0, 1); /* RECONSTRUCTED: OCR showed *double_door* -> "double_door", because the name is a C string literal (LEN 11 matches) */
H5P1 = add_pg(H5, 0.0, 1, 1);
H5P1V1 = add_vertex(H5P1, 0.0, 0.0);
H5P1V2 = add_vertex(H5P1, 1.75, 0.0);
H5P1V3 = add_vertex(H5P1, 1.75, 29.6);
H5P1V4 = add_vertex(H5P1, 0.0, 29.6);
H5P2 = add_pg(H5, 82.9, 0, 1);
H5P2V1 = add_vertex(H5P2, 0.0, 0.0);
H5P2V2 = add_vertex(H5P2, 1.75, 0.0);
H5P2V3 = add_vertex(H5P2, 1.75, 29.6);
H5P2V4 = add_vertex(H5P2, 0.0, 29.6);
/* link up vert edges of door */
add_edge(H5P1V1, H5P2V1);
add_edge(H5P1V2, H5P2V2);
add_edge(H5P1V3, H5P2V3);
add_edge(H5P1V4, H5P2V4);
add_ceiling(H5P1, H5P2);
add_instance("1door531", 8, H5, 103.3, 1937.4, 0.2, 1.75, 29.6, 0.0); /* RECONSTRUCTED: OCR showed *1door531* -> "1door531", because the name is a C string literal (LEN 8 matches) */
add_instance("2door531", 8, H5, 103.3, 1878.0, 0.2, 1.75, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *2door531* -> "2door531", because the name is a C string literal (LEN 8 matches) */
add_instance("1door529", 8, H5, 103.3, 1744.2, 0.2, 1.75, 29.6, 0.0);
add_instance("2door529", 8, H5, 103.3, 1684.8, 0.2, 1.75, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *2door529* -> "2door529", because the name is a C string literal (LEN 8 matches) */
add_instance("1door527", 8, H5, 103.3, 1522.1, 0.2, 1.75, 29.6, 0.0); /* RECONSTRUCTED: OCR showed 'ldoor527' -> "1door527", because the string is quoted like the others and the other leaves of the double doors are named 1door531 / 1door529 (LEN 8) */
add_instance("2door527", 8, H5, 103.3, 1462.7, 0.2, 1.75, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *2door527* -> "2door527", because the name is a C string literal (LEN 8 matches) */
add_instance("1door_office", 12, H5, 339.25, 402.3, 0.2, 1.75, 29.6, 0.0);
add_instance("2door_office", 12, H5, 339.25, 342.9, 0.2, 1.75, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *2door_office* -> "2door_office", because the name is a C string literal (LEN 12 matches) */
/* Notice that lights have no height */
H6 = add_ph("light", 5, W, 1, 1);
H6P1 = add_pg(H6, 0.0, 1, 1);
H6P1V1 = add_vertex(H6P1, 0.0, 0.0);
H6P1V2 = add_vertex(H6P1, 45.5, 0.0);
H6P1V3 = add_vertex(H6P1, 45.5, 21.25);
H6P1V4 = add_vertex(H6P1, 0.0, 21.25);
add_instance("light1", 6, H6, 26.25, 98.5, 102.0, 0.0, 0.0, 0.0);
add_instance("light2", 6, H6, 26.25, 362.75, 102.0, 0.0, 0.0, 0.0);
add_instance("light3", 6, H6, 26.25, 651.0, 102.0, 0.0, 0.0, 0.0);
add_instance("light4", 6, H6, 26.25, 915.25, 102.0, 0.0, 0.0, 0.0);
add_instance("light5", 6, H6, 26.25, 1251.5, 102.0, 0.0, 0.0, 0.0); /* RECONSTRUCTED: OCR showed *light5* -> "light5", because the name is a C string literal (LEN 6 matches) */
add_instance("light6", 6, H6, 26.25, 1539.75, 102.0, 0.0, 0.0, 0.0);
add_instance("light7", 6, H6, 26.25, 1828.0, 102.0, 0.0, 0.0, 0.0);
add_instance("light8", 6, H6, 26.25, 2140.25, 102.0, 0.0, 0.0, 0.0);
/* Since all molding sizes are different, we need to add a separate polyhedron for each one. But we still need to add one instance of each so it will appear in the model */
/* 37 different molding pieces */
H7 = add_ph("molding1", 8, W, 1, 1);
H7P1 = add_pg(H7, 0.0, 1, 1);
H7P1V1 = add_vertex(H7P1, 0.0, 0.0);
H7P1V2 = add_vertex(H7P1, 0.2, 0.0);
H7P1V3 = add_vertex(H7P1, 0.2, 237.5);
H7P1V4 = add_vertex(H7P1, 0.0, 237.5);
H7P2 = add_pg(H7, 3.875, 0, 1);
H7P2V1 = add_vertex(H7P2, 0.0, 0.0);
H7P2V2 = add_vertex(H7P2, 0.2, 0.0);
H7P2V3 = add_vertex(H7P2, 0.2, 237.5);
H7P2V4 = add_vertex(H7P2, 0.0, 237.5);
add_edge(H7P1V1, H7P2V1);
add_edge(H7P1V2, H7P2V2);
add_edge(H7P1V3, H7P2V3);
add_edge(H7P1V4, H7P2V4);
add_ceiling(H7P1, H7P2);
add_instance("molding1", 8, H7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
H8 = add_ph("molding2", 8, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding2* -> "molding2", because the name is a C string literal (LEN 8 matches) */
H8P1 = add_pg(H8, 0.0, 1, 1);
H8P1V1 = add_vertex(H8P1, 0.0, 0.0);
H8P1V2 = add_vertex(H8P1, 0.2, 0.0);
H8P1V3 = add_vertex(H8P1, 0.2, 434.5);
H8P1V4 = add_vertex(H8P1, 0.0, 434.5);
H8P2 = add_pg(H8, 3.875, 0, 1);
H8P2V1 = add_vertex(H8P2, 0.0, 0.0);
H8P2V2 = add_vertex(H8P2, 0.2, 0.0);
H8P2V3 = add_vertex(H8P2, 0.2, 434.5);
H8P2V4 = add_vertex(H8P2, 0.0, 434.5);
add_edge(H8P1V1, H8P2V1);
add_edge(H8P1V2, H8P2V2);
add_edge(H8P1V3, H8P2V3);
add_edge(H8P1V4, H8P2V4);
add_ceiling(H8P1, H8P2);
add_instance("molding2", 8, H8, 0.0, 277.2, 0.0, 0.0, 0.0, 0.0);
H9 = add_ph("molding3", 8, W, 1, 1);
H9P1 = add_pg(H9, 0.0, 1, 1); /* RECONSTRUCTED: OCR showed "add pg(H9, 0.0, 1.1)" -> add_pg(H9, 0.0, 1, 1), because every molding floor polygon is add_pg(Hn, 0.0, 1, 1) */
H9P1V1 = add_vertex(H9P1, 0.0, 0.0);
H9P1V2 = add_vertex(H9P1, 0.2, 0.0);
H9P1V3 = add_vertex(H9P1, 0.2, 72.5);
H9P1V4 = add_vertex(H9P1, 0.0, 72.5);
H9P2 = add_pg(H9, 3.875, 0, 1); /* RECONSTRUCTED: the OCR page layout printed this add_pg and the edge block after H10P2V2, and the edges before the H9P2 vertices -> moved back here in the order add_pg, vertices, edges, because each vertex must exist before add_edge uses it and every other molding strip is written in that order */
H9P2V1 = add_vertex(H9P2, 0.0, 0.0);
H9P2V2 = add_vertex(H9P2, 0.2, 0.0);
H9P2V3 = add_vertex(H9P2, 0.2, 72.5);
H9P2V4 = add_vertex(H9P2, 0.0, 72.5);
add_edge(H9P1V1, H9P2V1);
add_edge(H9P1V2, H9P2V2);
add_edge(H9P1V3, H9P2V3);
/* CORRECTED: thesis printed add_edge(H9P1V4,H9P2V3) before add_edge(H9P1V4,H9P2V4); the first edge is slanted (H9P1V4 is (0.0, 72.5), H9P2V3 is (0.2, 72.5)) and it doubles the vertical edge of H9P1V4 (2d+.h add_edge keeps the first call and ignores the second, so the original model got the slanted edge instead of the correct one); changed to: the slanted edge removed, add_edge(H9P1V4, H9P2V4) kept */
add_edge(H9P1V4, H9P2V4);
add_ceiling(H9P1, H9P2); /* RECONSTRUCTED: OCR text has no add_ceiling for H9 -> add_ceiling(H9P1, H9P2), because every other two-polygon polyhedron H2..H48 (except the flat light H6) links its floor to its ceiling, and H9P2 would otherwise be an orphan ceiling */
add_instance("molding3", 8, H9, 0.0, 751.4, 0.0, 0.0, 0.0, 0.0);
H10 = add_ph("molding4", 8, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding4* -> "molding4", because the name is a C string literal (LEN 8 matches) */
H10P1 = add_pg(H10, 0.0, 1, 1);
H10P1V1 = add_vertex(H10P1, 0.0, 0.0);
H10P1V2 = add_vertex(H10P1, 0.2, 0.0);
H10P1V3 = add_vertex(H10P1, 0.2, 71.9);
H10P1V4 = add_vertex(H10P1, 0.0, 71.9);
H10P2 = add_pg(H10, 3.875, 0, 1);
H10P2V1 = add_vertex(H10P2, 0.0, 0.0);
H10P2V2 = add_vertex(H10P2, 0.2, 0.0);
H10P2V3 = add_vertex(H10P2, 0.2, 71.9);
H10P2V4 = add_vertex(H10P2, 0.0, 71.9);
add_edge(H10P1V1, H10P2V1);
add_edge(H10P1V2, H10P2V2);
add_edge(H10P1V3, H10P2V3);
add_edge(H10P1V4, H10P2V4);
add_ceiling(H10P1, H10P2);
add_instance("molding4", 8, H10, 0.0, 863.6, 0.0, 0.0, 0.0, 0.0);
H11 = add_ph("molding5", 8, W, 1, 1);
H11P1 = add_pg(H11, 0.0, 1, 1);
H11P1V1 = add_vertex(H11P1, 0.0, 0.0);
H11P1V2 = add_vertex(H11P1, 0.2, 0.0);
H11P1V3 = add_vertex(H11P1, 0.2, 72.5);
H11P1V4 = add_vertex(H11P1, 0.0, 72.5);
H11P2 = add_pg(H11, 3.875, 0, 1);
H11P2V1 = add_vertex(H11P2, 0.0, 0.0);
H11P2V2 = add_vertex(H11P2, 0.2, 0.0);
H11P2V3 = add_vertex(H11P2, 0.2, 72.5);
H11P2V4 = add_vertex(H11P2, 0.0, 72.5);
add_edge(H11P1V1, H11P2V1);
add_edge(H11P1V2, H11P2V2);
add_edge(H11P1V3, H11P2V3);
add_edge(H11P1V4, H11P2V4);
add_ceiling(H11P1, H11P2);
add_instance("molding5", 8, H11, 0.0, 975.2, 0.0, 0.0, 0.0, 0.0);
H12 = add_ph("molding6", 8, W, 1, 1);
H12P1 = add_pg(H12, 0.0, 1, 1);
H12P1V1 = add_vertex(H12P1, 0.0, 0.0);
H12P1V2 = add_vertex(H12P1, 0.2, 0.0);
H12P1V3 = add_vertex(H12P1, 0.2, 72.3);
H12P1V4 = add_vertex(H12P1, 0.0, 72.3); /* RECONSTRUCTED: OCR showed "72, 3" -> 72.3, because H12P1V3 and H12P2V4 are at y 72.3 */
H12P2 = add_pg(H12, 3.875, 0, 1);
H12P2V1 = add_vertex(H12P2, 0.0, 0.0);
H12P2V2 = add_vertex(H12P2, 0.2, 0.0);
H12P2V3 = add_vertex(H12P2, 0.2, 72.3);
H12P2V4 = add_vertex(H12P2, 0.0, 72.3);
add_edge(H12P1V1, H12P2V1);
add_edge(H12P1V2, H12P2V2);
add_edge(H12P1V3, H12P2V3);
add_edge(H12P1V4, H12P2V4);
add_ceiling(H12P1, H12P2);
add_instance("molding6", 8, H12, 0.0, 1087.4, 0.0, 0.0, 0.0, 0.0);
H13 = add_ph("molding7", 8, W, 1, 1);
H13P1 = add_pg(H13, 0.0, 1, 1);
H13P1V1 = add_vertex(H13P1, 0.0, 0.0);
H13P1V2 = add_vertex(H13P1, 0.2, 0.0);
H13P1V3 = add_vertex(H13P1, 0.2, 72.0);
H13P1V4 = add_vertex(H13P1, 0.0, 72.0);
H13P2 = add_pg(H13, 3.875, 0, 1);
H13P2V1 = add_vertex(H13P2, 0.0, 0.0);
H13P2V2 = add_vertex(H13P2, 0.2, 0.0);
H13P2V3 = add_vertex(H13P2, 0.2, 72.0); /* RECONSTRUCTED: OCR showed "72, 0" -> 72.0, because H13P1V3 (0.2, 72.0) is joined to H13P2V3 */
H13P2V4 = add_vertex(H13P2, 0.0, 72.0);
add_edge(H13P1V1, H13P2V1);
add_edge(H13P1V2, H13P2V2);
add_edge(H13P1V3, H13P2V3);
add_edge(H13P1V4, H13P2V4);
add_ceiling(H13P1, H13P2);
add_instance("molding7", 8, H13, 0.0, 1199.4, 0.0, 0.0, 0.0, 0.0);
H14 = add_ph("molding8", 8, W, 1, 1);
H14P1 = add_pg(H14, 0.0, 1, 1);
H14P1V1 = add_vertex(H14P1, 0.0, 0.0);
H14P1V2 = add_vertex(H14P1, 0.2, 0.0);
H14P1V3 = add_vertex(H14P1, 0.2, 116.5);
H14P1V4 = add_vertex(H14P1, 0.0, 116.5);
H14P2 = add_pg(H14, 3.875, 0, 1); /* RECONSTRUCTED: OCR lost the closing ");" of add_pg(H14,3.875,0,1 and ran it into the next statement -> closed it, because every molding ceiling polygon is add_pg(Hn, 3.875, 0, 1) */
H14P2V1 = add_vertex(H14P2, 0.0, 0.0);
H14P2V2 = add_vertex(H14P2, 0.2, 0.0);
H14P2V3 = add_vertex(H14P2, 0.2, 116.5);
H14P2V4 = add_vertex(H14P2, 0.0, 116.5);
add_edge(H14P1V1, H14P2V1);
add_edge(H14P1V2, H14P2V2);
add_edge(H14P1V3, H14P2V3);
add_edge(H14P1V4, H14P2V4);
add_ceiling(H14P1, H14P2);
add_instance("molding8", 8, H14, 0.0, 1311.1, 0.0, 0.0, 0.0, 0.0);
H15 = add_ph("molding9", 8, W, 1, 1);
H15P1 = add_pg(H15, 0.0, 1, 1);
H15P1V1 = add_vertex(H15P1, 0.0, 0.0);
H15P1V2 = add_vertex(H15P1, 0.2, 0.0);
H15P1V3 = add_vertex(H15P1, 0.2, 22.7);
H15P1V4 = add_vertex(H15P1, 0.0, 22.7);
H15P2 = add_pg(H15, 3.875, 0, 1);
H15P2V1 = add_vertex(H15P2, 0.0, 0.0);
H15P2V2 = add_vertex(H15P2, 0.2, 0.0);
H15P2V3 = add_vertex(H15P2, 0.2, 22.7);
H15P2V4 = add_vertex(H15P2, 0.0, 22.7);
add_edge(H15P1V1, H15P2V1);
add_edge(H15P1V2, H15P2V2);
add_edge(H15P1V3, H15P2V3);
add_edge(H15P1V4, H15P2V4);
add_ceiling(H15P1, H15P2);
add_instance("molding9", 8, H15, 0.0, 1463.3, 0.0, 0.0, 0.0, 0.0);
H16 = add_ph("molding10", 9, W, 1, 1);
H16P1 = add_pg(H16, 0.0, 1, 1);
H16P1V1 = add_vertex(H16P1, 0.0, 0.0);
H16P1V2 = add_vertex(H16P1, 0.2, 0.0);
H16P1V3 = add_vertex(H16P1, 0.2, 19.3);
H16P1V4 = add_vertex(H16P1, 0.0, 19.3); /* RECONSTRUCTED: OCR showed "0, 0, 19.3" -> "0.0, 19.3", because H16P2V4 (0.0, 19.3) is joined to H16P1V4 */
H16P2 = add_pg(H16, 3.875, 0, 1);
H16P2V1 = add_vertex(H16P2, 0.0, 0.0);
H16P2V2 = add_vertex(H16P2, 0.2, 0.0);
H16P2V3 = add_vertex(H16P2, 0.2, 19.3);
H16P2V4 = add_vertex(H16P2, 0.0, 19.3);
add_edge(H16P1V1, H16P2V1);
add_edge(H16P1V2, H16P2V2);
add_edge(H16P1V3, H16P2V3);
add_edge(H16P1V4, H16P2V4);
add_ceiling(H16P1, H16P2);
add_instance("molding10", 9, H16, 0.0, 1562.0, 0.0, 0.0, 0.0, 0.0);
H17 = add_ph("molding11", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding1%* -> "molding11", because the sequence runs molding10 (H16), molding11, molding12 (H18), LEN is 9 and the instance of H17 is "molding11" */
H17P1 = add_pg(H17, 0.0, 1, 1);
H17P1V1 = add_vertex(H17P1, 0.0, 0.0);
H17P1V2 = add_vertex(H17P1, 0.2, 0.0);
H17P1V3 = add_vertex(H17P1, 0.2, 31.4);
H17P1V4 = add_vertex(H17P1, 0.0, 31.4);
H17P2 = add_pg(H17, 3.875, 0, 1);
H17P2V1 = add_vertex(H17P2, 0.0, 0.0);
H17P2V2 = add_vertex(H17P2, 0.2, 0.0);
H17P2V3 = add_vertex(H17P2, 0.2, 31.4); /* RECONSTRUCTED: the OCR page layout printed H17P2V3, H17P2V4, the H17 edges and add_ceiling(H17P1, H17P2) after H18P2V3 -> moved back before add_instance("molding11"), because H17 must be complete before its instance and H18P2V4 follows H18P2V3 directly */
H17P2V4 = add_vertex(H17P2, 0.0, 31.4);
add_edge(H17P1V1, H17P2V1);
add_edge(H17P1V2, H17P2V2);
add_edge(H17P1V3, H17P2V3);
add_edge(H17P1V4, H17P2V4);
add_ceiling(H17P1, H17P2);
add_instance("molding11", 9, H17, 0.0, 1619.0, 0.0, 0.0, 0.0, 0.0);
H18 = add_ph("molding12", 9, W, 1, 1);
H18P1 = add_pg(H18, 0.0, 1, 1);
H18P1V1 = add_vertex(H18P1, 0.0, 0.0);
H18P1V2 = add_vertex(H18P1, 0.2, 0.0);
H18P1V3 = add_vertex(H18P1, 0.2, 68.0);
H18P1V4 = add_vertex(H18P1, 0.0, 68.0);
H18P2 = add_pg(H18, 3.875, 0, 1);
H18P2V1 = add_vertex(H18P2, 0.0, 0.0);
H18P2V2 = add_vertex(H18P2, 0.2, 0.0);
H18P2V3 = add_vertex(H18P2, 0.2, 68.0);
H18P2V4 = add_vertex(H18P2, 0.0, 68.0);
add_edge(H18P1V1, H18P2V1);
add_edge(H18P1V2, H18P2V2);
add_edge(H18P1V3, H18P2V3);
add_edge(H18P1V4, H18P2V4);
add_ceiling(H18P1, H18P2);
add_instance("molding12", 9, H18, 0.0, 1684.5, 0.0, 0.0, 0.0, 0.0);
H19 = add_ph("molding13", 9, W, 1, 1);
H19P1 = add_pg(H19, 0.0, 1, 1);
H19P1V1 = add_vertex(H19P1, 0.0, 0.0);
H19P1V2 = add_vertex(H19P1, 0.2, 0.0);
H19P1V3 = add_vertex(H19P1, 0.2, 46.2);
H19P1V4 = add_vertex(H19P1, 0.0, 46.2);
H19P2 = add_pg(H19, 3.875, 0, 1);
H19P2V1 = add_vertex(H19P2, 0.0, 0.0);
H19P2V2 = add_vertex(H19P2, 0.2, 0.0);
H19P2V3 = add_vertex(H19P2, 0.2, 46.2);
H19P2V4 = add_vertex(H19P2, 0.0, 46.2);
add_edge(H19P1V1, H19P2V1);
add_edge(H19P1V2, H19P2V2);
add_edge(H19P1V3, H19P2V3);
add_edge(H19P1V4, H19P2V4);
add_ceiling(H19P1, H19P2);
add_instance("molding13", 9, H19, 0.0, 1788.2, 0.0, 0.0, 0.0, 0.0);
H20 = add_ph("molding14", 9, W, 1, 1);
H20P1 = add_pg(H20, 0.0, 1, 1);
H20P1V1 = add_vertex(H20P1, 0.0, 0.0);
H20P1V2 = add_vertex(H20P1, 0.2, 0.0);
H20P1V3 = add_vertex(H20P1, 0.2, 43.0);
H20P1V4 = add_vertex(H20P1, 0.0, 43.0);
H20P2 = add_pg(H20, 3.875, 0, 1);
H20P2V1 = add_vertex(H20P2, 0.0, 0.0);
H20P2V2 = add_vertex(H20P2, 0.2, 0.0);
H20P2V3 = add_vertex(H20P2, 0.2, 43.0);
H20P2V4 = add_vertex(H20P2, 0.0, 43.0);
add_edge(H20P1V1, H20P2V1);
add_edge(H20P1V2, H20P2V2);
add_edge(H20P1V3, H20P2V3);
add_edge(H20P1V4, H20P2V4);
add_ceiling(H20P1, H20P2);
add_instance("molding14", 9, H20, 0.0, 1874.1, 0.0, 0.0, 0.0, 0.0);
H21 = add_ph("molding15", 9, W, 1, 1);
H21P1 = add_pg(H21, 0.0, 1, 1);
H21P1V1 = add_vertex(H21P1, 0.0, 0.0);
H21P1V2 = add_vertex(H21P1, 0.2, 0.0);
H21P1V3 = add_vertex(H21P1, 0.2, 71.6); /* RECONSTRUCTED: OCR showed 11.6 -> 71.6, because H21P1V4 is (0.0, 71.6), H21P2V3 (0.2, 71.6) is joined to H21P1V3, and 1956.8 + 71.6 = 2028.4 ends 2 in before the room 530A jamb at 2030.4 like every other strip */
H21P1V4 = add_vertex(H21P1, 0.0, 71.6);
H21P2 = add_pg(H21, 3.875, 0, 1);
H21P2V1 = add_vertex(H21P2, 0.0, 0.0);
H21P2V2 = add_vertex(H21P2, 0.2, 0.0);
H21P2V3 = add_vertex(H21P2, 0.2, 71.6);
H21P2V4 = add_vertex(H21P2, 0.0, 71.6);
add_edge(H21P1V1, H21P2V1);
add_edge(H21P1V2, H21P2V2);
add_edge(H21P1V3, H21P2V3);
add_edge(H21P1V4, H21P2V4);
add_ceiling(H21P1, H21P2);
add_instance("molding15", 9, H21, 0.0, 1956.8, 0.0, 0.0, 0.0, 0.0);
H22 = add_ph("molding16", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding16* -> "molding16", because the name is a C string literal (LEN 9 matches) */
H22P1 = add_pg(H22, 0.0, 1, 1);
H22P1V1 = add_vertex(H22P1, 0.0, 0.0);
H22P1V2 = add_vertex(H22P1, 0.2, 0.0);
H22P1V3 = add_vertex(H22P1, 0.2, 125.0);
H22P1V4 = add_vertex(H22P1, 0.0, 125.0);
H22P2 = add_pg(H22, 3.875, 0, 1);
H22P2V1 = add_vertex(H22P2, 0.0, 0.0);
H22P2V2 = add_vertex(H22P2, 0.2, 0.0);
H22P2V3 = add_vertex(H22P2, 0.2, 125.0);
H22P2V4 = add_vertex(H22P2, 0.0, 125.0);
add_edge(H22P1V1, H22P2V1);
add_edge(H22P1V2, H22P2V2);
add_edge(H22P1V3, H22P2V3);
add_edge(H22P1V4, H22P2V4);
add_ceiling(H22P1, H22P2);
add_instance("molding16", 9, H22, 0.0, 2068.1, 0.0, 0.0, 0.0, 0.0);
H23 = add_ph("molding16b", 10, W, 1, 1); /* CORRECTED: thesis printed add_ph("molding9",8,W,1,1) for H23; class "molding9" is already used by H15 and class names must be unique (this strip, 19.0 in long at y 2232.8 between the 530B and 530C jambs, is an extra piece; its instance is named "molding16"); changed to "molding16b" (LEN 10), suffixed because "molding16" is the class of H22 */
H23P1 = add_pg(H23, 0.0, 1, 1);
H23P1V1 = add_vertex(H23P1, 0.0, 0.0);
H23P1V2 = add_vertex(H23P1, 0.2, 0.0);
H23P1V3 = add_vertex(H23P1, 0.2, 19.0); /* RECONSTRUCTED: OCR showed edd_vertex -> add_vertex, because all polygon vertices are created by add_vertex */
H23P1V4 = add_vertex(H23P1, 0.0, 19.0);
H23P2 = add_pg(H23, 3.875, 0, 1);
H23P2V1 = add_vertex(H23P2, 0.0, 0.0);
H23P2V2 = add_vertex(H23P2, 0.2, 0.0); /* RECONSTRUCTED: OCR lost the ";" after this statement and ran it into H23P2V3 -> split into two statements */
H23P2V3 = add_vertex(H23P2, 0.2, 19.0);
H23P2V4 = add_vertex(H23P2, 0.0, 19.0);
add_edge(H23P1V1, H23P2V1);
add_edge(H23P1V2, H23P2V2);
add_edge(H23P1V3, H23P2V3);
add_edge(H23P1V4, H23P2V4);
add_ceiling(H23P1, H23P2);
add_instance("molding16b", 10, H23, 0.0, 2232.8, 0.0, 0.0, 0.0, 0.0); /* CORRECTED: thesis printed add_instance("molding16", 9, H23, ...), the instance name of H22 copied for this extra strip; names are scoped by class, so that was legal, but every command noted the reused name; named after its class, "molding16b" (LEN 10) */
H24 = add_ph("molding17", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding17* -> "molding17", because the name is a C string literal (LEN 9 matches) */
H24P1 = add_pg(H24, 0.0, 1, 1);
H24P1V1 = add_vertex(H24P1, 0.0, 0.0);
H24P1V2 = add_vertex(H24P1, 0.2, 0.0);
H24P1V3 = add_vertex(H24P1, 0.2, 61.7);
H24P1V4 = add_vertex(H24P1, 0.0, 61.7); /* RECONSTRUCTED: OCR showed "add vertex" -> add_vertex, because all polygon vertices are created by add_vertex */
H24P2 = add_pg(H24, 3.875, 0, 1);
H24P2V1 = add_vertex(H24P2, 0.0, 0.0);
H24P2V2 = add_vertex(H24P2, 0.2, 0.0);
H24P2V3 = add_vertex(H24P2, 0.2, 61.7);
H24P2V4 = add_vertex(H24P2, 0.0, 61.7);
add_edge(H24P1V1, H24P2V1);
add_edge(H24P1V2, H24P2V2);
add_edge(H24P1V3, H24P2V3);
add_edge(H24P1V4, H24P2V4);
add_ceiling(H24P1, H24P2);
add_instance("molding17", 9, H24, 0.0, 2289.5, 0.0, 0.0, 0.0, 0.0);
H25 = add_ph("molding18", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding18* -> "molding18", because the name is a C string literal (LEN 9 matches) */
H25P1 = add_pg(H25, 0.0, 1, 1);
H25P1V1 = add_vertex(H25P1, 0.0, 0.0);
H25P1V2 = add_vertex(H25P1, 0.0, 177.3);
H25P1V3 = add_vertex(H25P1, -0.2, 177.3);
H25P1V4 = add_vertex(H25P1, -0.2, 0.0);
H25P2 = add_pg(H25, 3.875, 0, 1);
H25P2V1 = add_vertex(H25P2, 0.0, 0.0);
H25P2V2 = add_vertex(H25P2, 0.0, 177.3); /* RECONSTRUCTED: OCR showed "177, 3" -> 177.3, because H25P1V2 (0.0, 177.3) is joined to H25P2V2 */
H25P2V3 = add_vertex(H25P2, -0.2, 177.3);
H25P2V4 = add_vertex(H25P2, -0.2, 0.0); /* RECONSTRUCTED: OCR showed "add_vert gamma (" (a LaTeX gamma) -> add_vertex(, because all polygon vertices are created by add_vertex */
add_edge(H25P1V1, H25P2V1);
add_edge(H25P1V2, H25P2V2);
add_edge(H25P1V3, H25P2V3);
add_edge(H25P1V4, H25P2V4);
add_ceiling(H25P1, H25P2);
add_instance("molding18", 9, H25, 98.0, 2173.9, 0.0, 0.0, 0.0, 0.0);
H26 = add_ph("molding19", 9, W, 1, 1);
H26P1 = add_pg(H26, 0.0, 1, 1);
H26P1V1 = add_vertex(H26P1, 0.0, 0.0);
H26P1V2 = add_vertex(H26P1, 0.0, 194.5);
H26P1V3 = add_vertex(H26P1, -0.2, 194.5);
H26P1V4 = add_vertex(H26P1, -0.2, 0.0);
H26P2 = add_pg(H26, 3.875, 0, 1);
H26P2V1 = add_vertex(H26P2, 0.0, 0.0);
H26P2V2 = add_vertex(H26P2, 0.0, 194.5);
H26P2V3 = add_vertex(H26P2, -0.2, 194.5);
H26P2V4 = add_vertex(H26P2, -0.2, 0.0);
add_edge(H26P1V1, H26P2V1);
add_edge(H26P1V2, H26P2V2);
add_edge(H26P1V3, H26P2V3);
add_edge(H26P1V4, H26P2V4);
add_ceiling(H26P1, H26P2);
add_instance("molding19", 9, H26, 98.0, 1939.7, 0.0, 0.0, 0.0, 0.0);
H27 = add_ph("molding20", 9, W, 1, 1);
H27P1 = add_pg(H27, 0.0, 1, 1);
H27P1V1 = add_vertex(H27P1, 0.0, 0.0);
H27P1V2 = add_vertex(H27P1, 0.0, 129.2);
H27P1V3 = add_vertex(H27P1, -0.2, 129.2);
H27P1V4 = add_vertex(H27P1, -0.2, 0.0);
H27P2 = add_pg(H27, 3.875, 0, 1);
H27P2V1 = add_vertex(H27P2, 0.0, 0.0);
H27P2V2 = add_vertex(H27P2, 0.0, 129.2);
H27P2V3 = add_vertex(H27P2, -0.2, 129.2);
H27P2V4 = add_vertex(H27P2, -0.2, 0.0);
add_edge(H27P1V1, H27P2V1);
add_edge(H27P1V2, H27P2V2);
add_edge(H27P1V3, H27P2V3);
add_edge(H27P1V4, H27P2V4);
add_ceiling(H27P1, H27P2);
add_instance("molding20", 9, H27, 98.0, 1746.5, 0.0, 0.0, 0.0, 0.0);
H28 = add_ph("molding21", 9, W, 1, 1);
H28P1 = add_pg(H28, 0.0, 1, 1);
H28P1V1 = add_vertex(H28P1, 0.0, 0.0);
H28P1V2 = add_vertex(H28P1, 0.0, 158.1);
H28P1V3 = add_vertex(H28P1, -0.2, 158.1);
H28P1V4 = add_vertex(H28P1, -0.2, 0.0); /* RECONSTRUCTED: OCR showed "add vertex" -> add_vertex, because all polygon vertices are created by add_vertex */
H28P2 = add_pg(H28, 3.875, 0, 1);
H28P2V1 = add_vertex(H28P2, 0.0, 0.0);
H28P2V2 = add_vertex(H28P2, 0.0, 158.1);
H28P2V3 = add_vertex(H28P2, -0.2, 158.1);
H28P2V4 = add_vertex(H28P2, -0.2, 0.0);
add_edge(H28P1V1, H28P2V1);
add_edge(H28P1V2, H28P2V2);
add_edge(H28P1V3, H28P2V3);
add_edge(H28P1V4, H28P2V4);
add_ceiling(H28P1, H28P2);
add_instance("molding21", 9, H28, 98.0, 1524.4, 0.0, 0.0, 0.0, 0.0);
H29 = add_ph("molding22", 9, W, 1, 1);
H29P1 = add_pg(H29, 0.0, 1, 1);
H29P1V1 = add_vertex(H29P1, 0.0, 0.0);
H29P1V2 = add_vertex(H29P1, 0.0, 115.7);
H29P1V3 = add_vertex(H29P1, -0.2, 115.7);
H29P1V4 = add_vertex(H29P1, -0.2, 0.0);
H29P2 = add_pg(H29, 3.875, 0, 1);
H29P2V1 = add_vertex(H29P2, 0.0, 0.0);
H29P2V2 = add_vertex(H29P2, 0.0, 115.7);
H29P2V3 = add_vertex(H29P2, -0.2, 115.7);
H29P2V4 = add_vertex(H29P2, -0.2, 0.0);
add_edge(H29P1V1, H29P2V1);
add_edge(H29P1V2, H29P2V2);
add_edge(H29P1V3, H29P2V3);
add_edge(H29P1V4, H29P2V4);
add_ceiling(H29P1, H29P2);
add_instance("molding22", 9, H29, 98.0, 1344.7, 0.0, 0.0, 0.0, 0.0);
H30 = add_ph("molding23", 9, W, 1, 1);
H30P1 = add_pg(H30, 0.0, 1, 1);
H30P1V1 = add_vertex(H30P1, 0.0, 0.0);
H30P1V2 = add_vertex(H30P1, 0.0, 184.2);
H30P1V3 = add_vertex(H30P1, -0.2, 184.2);
H30P1V4 = add_vertex(H30P1, -0.2, 0.0);
H30P2 = add_pg(H30, 3.875, 0, 1);
H30P2V1 = add_vertex(H30P2, 0.0, 0.0);
H30P2V2 = add_vertex(H30P2, 0.0, 184.2);
H30P2V3 = add_vertex(H30P2, -0.2, 184.2);
H30P2V4 = add_vertex(H30P2, -0.2, 0.0);
add_edge(H30P1V1, H30P2V1);
add_edge(H30P1V2, H30P2V2);
add_edge(H30P1V3, H30P2V3);
add_edge(H30P1V4, H30P2V4);
add_ceiling(H30P1, H30P2);
add_instance("molding23", 9, H30, 98.0, 1120.8, 0.0, 0.0, 0.0, 0.0);
H46 = add_ph("molding24", 9, W, 1, 1);
H46P1 = add_pg(H46, 0.0, 1, 1);
H46P1V1 = add_vertex(H46P1, 0.0, 0.0);
H46P1V2 = add_vertex(H46P1, 0.0, 202.0);
H46P1V3 = add_vertex(H46P1, -0.2, 202.0);
H46P1V4 = add_vertex(H46P1, -0.2, 0.0);
H46P2 = add_pg(H46, 3.875, 0, 1);
H46P2V1 = add_vertex(H46P2, 0.0, 0.0);
H46P2V2 = add_vertex(H46P2, 0.0, 202.0);
H46P2V3 = add_vertex(H46P2, -0.2, 202.0);
H46P2V4 = add_vertex(H46P2, -0.2, 0.0);
add_edge(H46P1V1, H46P2V1);
add_edge(H46P1V2, H46P2V2);
add_edge(H46P1V3, H46P2V3);
add_edge(H46P1V4, H46P2V4);
add_ceiling(H46P1, H46P2);
add_instance("molding24", 9, H46, 98.0, 877.1, 0.0, 0.0, 0.0, 0.0);
H31 = add_ph("molding25", 9, W, 1, 1);
H31P1 = add_pg(H31, 0.0, 1, 1);
H31P1V1 = add_vertex(H31P1, 0.0, 0.0);
H31P1V2 = add_vertex(H31P1, 0.0, 32.0);
H31P1V3 = add_vertex(H31P1, -0.2, 32.0);
H31P1V4 = add_vertex(H31P1, -0.2, 0.0);
H31P2 = add_pg(H31, 3.875, 0, 1);
H31P2V1 = add_vertex(H31P2, 0.0, 0.0);
H31P2V2 = add_vertex(H31P2, 0.0, 32.0);
H31P2V3 = add_vertex(H31P2, -0.2, 32.0); /* RECONSTRUCTED: OCR showed "32, 0" -> 32.0, because H31P1V3 (-0.2, 32.0) is joined to H31P2V3 */
H31P2V4 = add_vertex(H31P2, -0.2, 0.0);
add_edge(H31P1V1, H31P2V1);
add_edge(H31P1V2, H31P2V2);
add_edge(H31P1V3, H31P2V3);
add_edge(H31P1V4, H31P2V4);
add_ceiling(H31P1, H31P2);
add_instance("molding25", 9, H31, 98.0, 798.1, 0.0, 0.0, 0.0, 0.0);
H32 = add_ph("molding26", 9, W, 1, 1);
H32P1 = add_pg(H32, 0.0, 1, 1);
H32P1V1 = add_vertex(H32P1, 0.0, 0.0);
H32P1V2 = add_vertex(H32P1, 0.0, 191.9);
H32P1V3 = add_vertex(H32P1, -0.2, 191.9);
H32P1V4 = add_vertex(H32P1, -0.2, 0.0);
H32P2 = add_pg(H32, 3.875, 0, 1);
H32P2V1 = add_vertex(H32P2, 0.0, 0.0);
H32P2V2 = add_vertex(H32P2, 0.0, 191.9);
H32P2V3 = add_vertex(H32P2, -0.2, 191.9);
H32P2V4 = add_vertex(H32P2, -0.2, 0.0);
add_edge(H32P1V1, H32P2V1);
add_edge(H32P1V2, H32P2V2);
add_edge(H32P1V3, H32P2V3);
add_edge(H32P1V4, H32P2V4);
add_ceiling(H32P1, H32P2);
add_instance("molding26", 9, H32, 98.0, 566.5, 0.0, 0.0, 0.0, 0.0);
H33 = add_ph("molding27", 9, W, 1, 1);
H33P1 = add_pg(H33, 0.0, 1, 1);
H33P1V1 = add_vertex(H33P1, 0.0, 0.0);
H33P1V2 = add_vertex(H33P1, 0.0, 112.9);
H33P1V3 = add_vertex(H33P1, -0.2, 112.9);
H33P1V4 = add_vertex(H33P1, -0.2, 0.0);
H33P2 = add_pg(H33, 3.875, 0, 1);
H33P2V1 = add_vertex(H33P2, 0.0, 0.0);
H33P2V2 = add_vertex(H33P2, 0.0, 112.9);
H33P2V3 = add_vertex(H33P2, -0.2, 112.9);
H33P2V4 = add_vertex(H33P2, -0.2, 0.0);
add_edge(H33P1V1, H33P2V1);
add_edge(H33P1V2, H33P2V2);
add_edge(H33P1V3, H33P2V3);
add_edge(H33P1V4, H33P2V4);
add_ceiling(H33P1, H33P2);
add_instance("molding27", 9, H33, 98.0, 413.9, 0.0, 0.0, 0.0, 0.0);
H34 = add_ph("molding28", 9, W, 1, 1);
H34P1 = add_pg(H34, 0.0, 1, 1);
H34P1V1 = add_vertex(H34P1, 0.0, 0.0);
H34P1V2 = add_vertex(H34P1, 0.0, -0.2);
H34P1V3 = add_vertex(H34P1, 157.9, -0.2);
H34P1V4 = add_vertex(H34P1, 157.9, 0.0);
H34P2 = add_pg(H34, 3.875, 0, 1);
H34P2V1 = add_vertex(H34P2, 0.0, 0.0);
H34P2V2 = add_vertex(H34P2, 0.0, -0.2);
H34P2V3 = add_vertex(H34P2, 157.9, -0.2);
H34P2V4 = add_vertex(H34P2, 157.9, 0.0);
add_edge(H34P1V1, H34P2V1);
add_edge(H34P1V2, H34P2V2);
add_edge(H34P1V3, H34P2V3);
add_edge(H34P1V4, H34P2V4);
add_ceiling(H34P1, H34P2);
add_instance("molding28", 9, H34, 98.0, 413.9, 0.0, 0.0, 0.0, 0.0);
H35 = add_ph("molding29", 9, W, 1, 1);
H35P1 = add_pg(H35, 0.0, 1, 1);
H35P1V1 = add_vertex(H35P1, 0.0, 0.0);
H35P1V2 = add_vertex(H35P1, 0.0, -0.2);
H35P1V3 = add_vertex(H35P1, 41.6, -0.2);
H35P1V4 = add_vertex(H35P1, 41.6, 0.0);
H35P2 = add_pg(H35, 3.875, 0, 1);
H35P2V1 = add_vertex(H35P2, 0.0, 0.0);
H35P2V2 = add_vertex(H35P2, 0.0, -0.2);
H35P2V3 = add_vertex(H35P2, 41.6, -0.2);
H35P2V4 = add_vertex(H35P2, 41.6, 0.0);
add_edge(H35P1V1, H35P2V1);
add_edge(H35P1V2, H35P2V2);
add_edge(H35P1V3, H35P2V3);
add_edge(H35P1V4, H35P2V4);
add_ceiling(H35P1, H35P2);
add_instance("molding29", 9, H35, 295.9, 413.9, 0.0, 0.0, 0.0, 0.0);
H36 = add_ph("molding30", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding30* -> "molding30", because the name is a C string literal (LEN 9 matches) */
H36P1 = add_pg(H36, 0.0, 1, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,9.3), (0.0,9.3); that ring is clockwise seen from above (signed area -1.86) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H36P1V1 = add_vertex(H36P1, 0.0, 0.0);
H36P1V4 = add_vertex(H36P1, 0.0, 9.3);
H36P1V3 = add_vertex(H36P1, -0.2, 9.3);
H36P1V2 = add_vertex(H36P1, -0.2, 0.0);
H36P2 = add_pg(H36, 3.875, 0, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,9.3), (0.0,9.3); that ring is clockwise seen from above (signed area -1.86) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H36P2V1 = add_vertex(H36P2, 0.0, 0.0);
H36P2V4 = add_vertex(H36P2, 0.0, 9.3);
H36P2V3 = add_vertex(H36P2, -0.2, 9.3);
H36P2V2 = add_vertex(H36P2, -0.2, 0.0);
add_edge(H36P1V1, H36P2V1);
add_edge(H36P1V2, H36P2V2);
add_edge(H36P1V3, H36P2V3);
add_edge(H36P1V4, H36P2V4);
add_ceiling(H36P1, H36P2);
add_instance("molding30", 9, H36, 337.5, 404.6, 0.0, 0.0, 0.0, 0.0);
H37 = add_ph("molding31", 9, W, 1, 1);
H37P1 = add_pg(H37, 0.0, 1, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,28.4), (0.0,28.4); that ring is clockwise seen from above (signed area -5.68) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H37P1V1 = add_vertex(H37P1, 0.0, 0.0);
H37P1V4 = add_vertex(H37P1, 0.0, 28.4);
H37P1V3 = add_vertex(H37P1, -0.2, 28.4);
H37P1V2 = add_vertex(H37P1, -0.2, 0.0);
H37P2 = add_pg(H37, 3.875, 0, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,28.4), (0.0,28.4); that ring is clockwise seen from above (signed area -5.68) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H37P2V1 = add_vertex(H37P2, 0.0, 0.0);
H37P2V4 = add_vertex(H37P2, 0.0, 28.4);
H37P2V3 = add_vertex(H37P2, -0.2, 28.4);
H37P2V2 = add_vertex(H37P2, -0.2, 0.0);
add_edge(H37P1V1, H37P2V1);
add_edge(H37P1V2, H37P2V2);
add_edge(H37P1V3, H37P2V3);
add_edge(H37P1V4, H37P2V4);
add_ceiling(H37P1, H37P2);
add_instance("molding31", 9, H37, 337.5, 312.2, 0.0, 0.0, 0.0, 0.0);
H38 = add_ph("molding32", 9, W, 1, 1);
H38P1 = add_pg(H38, 0.0, 1, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,5.1), (0.0,5.1); that ring is clockwise seen from above (signed area -1.02) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H38P1V1 = add_vertex(H38P1, 0.0, 0.0);
H38P1V4 = add_vertex(H38P1, 0.0, 5.1);
H38P1V3 = add_vertex(H38P1, -0.2, 5.1);
H38P1V2 = add_vertex(H38P1, -0.2, 0.0);
H38P2 = add_pg(H38, 3.875, 0, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,5.1), (0.0,5.1); that ring is clockwise seen from above (signed area -1.02) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H38P2V1 = add_vertex(H38P2, 0.0, 0.0);
H38P2V4 = add_vertex(H38P2, 0.0, 5.1);
H38P2V3 = add_vertex(H38P2, -0.2, 5.1);
H38P2V2 = add_vertex(H38P2, -0.2, 0.0);
add_edge(H38P1V1, H38P2V1);
add_edge(H38P1V2, H38P2V2);
add_edge(H38P1V3, H38P2V3);
add_edge(H38P1V4, H38P2V4);
add_ceiling(H38P1, H38P2);
add_instance("molding32", 9, H38, 337.5, 267.4, 0.0, 0.0, 0.0, 0.0);
H39 = add_ph("molding33", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding33* -> "molding33", because the name is a C string literal (LEN 9 matches) */
H39P1 = add_pg(H39, 0.0, 1, 1);
H39P1V1 = add_vertex(H39P1, 0.0, 0.0);
H39P1V2 = add_vertex(H39P1, 30.6, 0.0);
H39P1V3 = add_vertex(H39P1, 30.6, 0.2);
H39P1V4 = add_vertex(H39P1, 0.0, 0.2);
H39P2 = add_pg(H39, 3.875, 0, 1);
H39P2V1 = add_vertex(H39P2, 0.0, 0.0);
H39P2V2 = add_vertex(H39P2, 30.6, 0.0);
H39P2V3 = add_vertex(H39P2, 30.6, 0.2);
H39P2V4 = add_vertex(H39P2, 0.0, 0.2);
add_edge(H39P1V1, H39P2V1);
add_edge(H39P1V2, H39P2V2);
add_edge(H39P1V3, H39P2V3);
add_edge(H39P1V4, H39P2V4);
add_ceiling(H39P1, H39P2);
add_instance("molding33", 9, H39, 306.9, 267.4, 0.0, 0.0, 0.0, 0.0);
H40 = add_ph("molding34", 9, W, 1, 1);
H40P1 = add_pg(H40, 0.0, 1, 1);
H40P1V1 = add_vertex(H40P1, 0.0, 0.0);
H40P1V2 = add_vertex(H40P1, 56.7, 0.0);
H40P1V3 = add_vertex(H40P1, 56.7, 0.2);
H40P1V4 = add_vertex(H40P1, 0.0, 0.2);
H40P2 = add_pg(H40, 3.875, 0, 1);
H40P2V1 = add_vertex(H40P2, 0.0, 0.0);
H40P2V2 = add_vertex(H40P2, 56.7, 0.0);
H40P2V3 = add_vertex(H40P2, 56.7, 0.2);
H40P2V4 = add_vertex(H40P2, 0.0, 0.2);
add_edge(H40P1V1, H40P2V1);
add_edge(H40P1V2, H40P2V2);
add_edge(H40P1V3, H40P2V3);
add_edge(H40P1V4, H40P2V4);
add_ceiling(H40P1, H40P2);
add_instance("molding34", 9, H40, 192.2, 267.4, 0.0, 0.0, 0.0, 0.0);
H41 = add_ph("molding35", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding35* -> "molding35", because the name is a C string literal (LEN 9 matches) */
H41P1 = add_pg(H41, 0.0, 1, 1);
H41P1V1 = add_vertex(H41P1, 0.0, 0.0);
H41P1V2 = add_vertex(H41P1, 36.2, 0.0);
H41P1V3 = add_vertex(H41P1, 36.2, 0.2);
H41P1V4 = add_vertex(H41P1, 0.0, 0.2);
H41P2 = add_pg(H41, 3.875, 0, 1);
H41P2V1 = add_vertex(H41P2, 0.0, 0.0);
H41P2V2 = add_vertex(H41P2, 36.2, 0.0);
H41P2V3 = add_vertex(H41P2, 36.2, 0.2);
H41P2V4 = add_vertex(H41P2, 0.0, 0.2);
add_edge(H41P1V1, H41P2V1); /* RECONSTRUCTED: OCR showed "add edge" -> add_edge, because the statement links H41P1V1 to H41P2V1 like the three that follow */
add_edge(H41P1V2, H41P2V2);
add_edge(H41P1V3, H41P2V3);
add_edge(H41P1V4, H41P2V4);
add_ceiling(H41P1, H41P2);
add_instance("molding35", 9, H41, 98.0, 267.4, 0.0, 0.0, 0.0, 0.0);
H42 = add_ph("molding36", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding36* -> "molding36", because the name is a C string literal (LEN 9 matches) */
H42P1 = add_pg(H42, 0.0, 1, 1);
H42P1V1 = add_vertex(H42P1, 0.0, 0.0);
H42P1V2 = add_vertex(H42P1, 0.0, -0.2);
H42P1V3 = add_vertex(H42P1, 165.4, -0.2);
H42P1V4 = add_vertex(H42P1, 165.4, 0.0);
H42P2 = add_pg(H42, 3.875, 0, 1);
H42P2V1 = add_vertex(H42P2, 0.0, 0.0);
H42P2V2 = add_vertex(H42P2, 0.0, -0.2);
H42P2V3 = add_vertex(H42P2, 165.4, -0.2);
H42P2V4 = add_vertex(H42P2, 165.4, 0.0);
add_edge(H42P1V1, H42P2V1);
add_edge(H42P1V2, H42P2V2);
add_edge(H42P1V3, H42P2V3);
add_edge(H42P1V4, H42P2V4);
add_ceiling(H42P1, H42P2);
add_instance("molding36", 9, H42, 98.0, 102.0, 0.0, 0.0, 0.0, 0.0); /* UNCERTAIN: H42 is built along +x (0.0..165.4 by -0.2..0.0), but at (98.0, 102.0) it should trim the hallway wall x = 98.0, which runs along y from the stairwell jamb (100.0) to the lobby corner (267.4 = 102.0 + 165.4); as printed the strip lies inside the solid wall east of the hallway. It was probably meant to be built like molding37 (x -0.2..0.0, y 0.0..165.4), but that is a guess, so it is kept as printed */
H43 = add_ph("molding37", 9, W, 1, 1); /* RECONSTRUCTED: OCR showed *molding37* -> "molding37", because the name is a C string literal (LEN 9 matches) */
H43P1 = add_pg(H43, 0.0, 1, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,62.3), (0.0,62.3); that ring is clockwise seen from above (signed area -12.46) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H43P1V1 = add_vertex(H43P1, 0.0, 0.0);
H43P1V4 = add_vertex(H43P1, 0.0, 62.3);
H43P1V3 = add_vertex(H43P1, -0.2, 62.3);
H43P1V2 = add_vertex(H43P1, -0.2, 0.0);
H43P2 = add_pg(H43, 3.875, 0, 1); /* CORRECTED: thesis printed the vertices in the order V1,V2,V3,V4 = (0.0,0.0), (-0.2,0.0), (-0.2,62.3), (0.0,62.3); that ring is clockwise seen from above (signed area -12.46) but polygons of obstacle polyhedra must be counter-clockwise; changed to the vertex order V1,V4,V3,V2 (same coordinates, same names, so the vertical edges are unchanged) */
H43P2V1 = add_vertex(H43P2, 0.0, 0.0);
H43P2V4 = add_vertex(H43P2, 0.0, 62.3);
H43P2V3 = add_vertex(H43P2, -0.2, 62.3);
H43P2V2 = add_vertex(H43P2, -0.2, 0.0);
add_edge(H43P1V1, H43P2V1);
add_edge(H43P1V2, H43P2V2);
add_edge(H43P1V3, H43P2V3);
add_edge(H43P1V4, H43P2V4);
add_ceiling(H43P1, H43P2);
add_instance("molding37", 9, H43, 98.0, 0.0, 0.0, 0.0, 0.0, 0.0); /* RECONSTRUCTED: printed with seven numbers "98.0,0.0,0.0,0.0,0.0,0.0,0.0" -> six (X 98.0, Y 0.0, Z 0.0, PIVOT 0.0/0.0, ROT 0.0), because add_instance takes X,Y,Z,PIVOT_X,PIVOT_Y,ROT and all the surplus values are 0.0, so dropping one zero is unambiguous */
H44 = add_ph("electric_panel", 14, W, 1, 1);
H44P1 = add_pg(H44, 0.0, 1, 1);
H44P1V1 = add_vertex(H44P1, 0.0, 0.0);
H44P1V2 = add_vertex(H44P1, 0.0, 47.0);
H44P1V3 = add_vertex(H44P1, -0.2, 47.0);
H44P1V4 = add_vertex(H44P1, -0.2, 0.0);
H44P2 = add_pg(H44, 86.0, 0, 1);
H44P2V1 = add_vertex(H44P2, 0.0, 0.0);
H44P2V2 = add_vertex(H44P2, 0.0, 47.0);
H44P2V3 = add_vertex(H44P2, -0.2, 47.0);
H44P2V4 = add_vertex(H44P2, -0.2, 0.0);
add_edge(H44P1V1, H44P2V1);
add_edge(H44P1V2, H44P2V2);
add_edge(H44P1V3, H44P2V3);
add_edge(H44P1V4, H44P2V4);
add_ceiling(H44P1, H44P2);
add_instance("electric_panel1", 15, H44, 98.0, 830.1, 0.0, 0.0, 0.0, 0.0);
H45 = add_ph("room_label", 10, W, 1, 1);
H45P1 = add_pg(H45, 57.6, 1, 1);
H45P1V1 = add_vertex(H45P1, 0.0, 0.0);
H45P1V2 = add_vertex(H45P1, 0.0, 7.0);
H45P1V3 = add_vertex(H45P1, -0.2, 7.0);
H45P1V4 = add_vertex(H45P1, -0.2, 0.0);
H45P2 = add_pg(H45, 64.6, 0, 1);
H45P2V1 = add_vertex(H45P2, 0.0, 0.0);
H45P2V2 = add_vertex(H45P2, 0.0, 7.0);
H45P2V3 = add_vertex(H45P2, -0.2, 7.0);
H45P2V4 = add_vertex(H45P2, -0.2, 0.0);
add_edge(H45P1V1, H45P2V1);
add_edge(H45P1V2, H45P2V2);
add_edge(H45P1V3, H45P2V3);
add_edge(H45P1V4, H45P2V4);
add_ceiling(H45P1, H45P2);
add_instance("office_label", 12, H45, 337.5, 331.1, 0.0, 0.0, 0.0, 0.0);
add_instance("511_label", 9, H45, 337.5, 314.9, 0.0, 0.0, 0.0, 0.0);
H47 = add_ph("elevator_control", 16, W, 1, 1);
H47P1 = add_pg(H47, 42.0, 1, 1);
H47P1V1 = add_vertex(H47P1, 0.0, 0.0);
H47P1V2 = add_vertex(H47P1, 7.0, 0.0);
H47P1V3 = add_vertex(H47P1, 7.0, 0.2);
H47P1V4 = add_vertex(H47P1, 0.0, 0.2);
H47P2 = add_pg(H47, 64.6, 0, 1);
H47P2V1 = add_vertex(H47P2, 0.0, 0.0);
H47P2V2 = add_vertex(H47P2, 7.0, 0.0);
H47P2V3 = add_vertex(H47P2, 7.0, 0.2);
H47P2V4 = add_vertex(H47P2, 0.0, 0.2);
add_edge(H47P1V1, H47P2V1);
add_edge(H47P1V2, H47P2V2);
add_edge(H47P1V3, H47P2V3);
add_edge(H47P1V4, H47P2V4);
add_ceiling(H47P1, H47P2);
add_instance("elevator_control", 16, H47, 216.9, 267.4, 0.0, 0.0, 0.0, 0.0);
H48 = add_ph("bulletin_board", 14, W, 1, 1);
H48P1 = add_pg(H48, 36.5, 1, 1);
H48P1V1 = add_vertex(H48P1, 0.0, 0.0);
H48P1V2 = add_vertex(H48P1, 0.0, -3.25);
H48P1V3 = add_vertex(H48P1, 144.1, -3.25);
H48P1V4 = add_vertex(H48P1, 144.1, 0.0);
H48P2 = add_pg(H48, 84.5, 0, 1);
H48P2V1 = add_vertex(H48P2, 0.0, 0.0);
H48P2V2 = add_vertex(H48P2, 0.0, -3.25);
H48P2V3 = add_vertex(H48P2, 144.1, -3.25);
H48P2V4 = add_vertex(H48P2, 144.1, 0.0);
add_edge(H48P1V1, H48P2V1);
add_edge(H48P1V2, H48P2V2);
add_edge(H48P1V3, H48P2V3);
add_edge(H48P1V4, H48P2V4);
add_ceiling(H48P1, H48P2);
add_instance("bulletin_board", 14, H48, 105.9, 413.9, 0.0, 0.0, 0.0, 0.0);
/* return pointer to this entire world structure */
return W;
}
