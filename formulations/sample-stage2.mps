* agvplan flow MILP, stage 2: minimise preference, distance capped
* nodes are named by their index in the graph file (0-based)
* start 0 (depot), end 6 (goal), 2 mandatory
NAME agvplan-flow
ROWS
 N obj
 E start_0
 E balance_1
 E balance_2
 E balance_3
 E balance_4
 E balance_5
 E end_6
 G visit_3
 G visit_5
 L link_3_0_1
 L link_3_0_2
 L link_3_1_2
 L link_3_2_1
 L link_3_1_3
 L link_3_2_3
 L link_3_2_4
 L link_3_4_2
 L link_3_5_3
 L link_3_4_3
 L link_3_5_4
 L link_3_4_5
 L link_3_5_6
 L link_3_6_5
 L link_3_4_6
 L link_3_6_4
 E com_3_0
 E com_3_1
 E com_3_2
 E com_3_3
 E com_3_4
 E com_3_5
 E com_3_6
 L link_5_0_1
 L link_5_0_2
 L link_5_1_2
 L link_5_2_1
 L link_5_1_3
 L link_5_3_1
 L link_5_2_3
 L link_5_3_2
 L link_5_2_4
 L link_5_4_2
 L link_5_3_5
 L link_5_3_4
 L link_5_4_3
 L link_5_4_5
 L link_5_6_5
 L link_5_4_6
 L link_5_6_4
 E com_5_0
 E com_5_1
 E com_5_2
 E com_5_3
 E com_5_4
 E com_5_5
 E com_5_6
 L cap_distance
COLUMNS
 MARKER0 'MARKER' 'INTORG'
 x_0_1 obj 0.1
 x_0_1 start_0 -1
 x_0_1 balance_1 1
 x_0_1 link_3_0_1 -1
 x_0_1 link_5_0_1 -1
 x_0_1 cap_distance 120
 x_1_0 obj 0.1
 x_1_0 start_0 1
 x_1_0 balance_1 -1
 x_1_0 cap_distance 120
 x_0_2 obj 0.02
 x_0_2 start_0 -1
 x_0_2 balance_2 1
 x_0_2 link_3_0_2 -1
 x_0_2 link_5_0_2 -1
 x_0_2 cap_distance 200
 x_2_0 obj 0.02
 x_2_0 start_0 1
 x_2_0 balance_2 -1
 x_2_0 cap_distance 200
 x_1_2 obj 0.3
 x_1_2 balance_1 -1
 x_1_2 balance_2 1
 x_1_2 link_3_1_2 -1
 x_1_2 link_5_1_2 -1
 x_1_2 cap_distance 90
 x_2_1 obj 0.3
 x_2_1 balance_1 1
 x_2_1 balance_2 -1
 x_2_1 link_3_2_1 -1
 x_2_1 link_5_2_1 -1
 x_2_1 cap_distance 90
 x_1_3 obj 0.4
 x_1_3 balance_1 -1
 x_1_3 balance_3 1
 x_1_3 visit_3 1
 x_1_3 link_3_1_3 -1
 x_1_3 link_5_1_3 -1
 x_1_3 cap_distance 150
 x_3_1 obj 0.4
 x_3_1 balance_1 1
 x_3_1 balance_3 -1
 x_3_1 link_5_3_1 -1
 x_3_1 cap_distance 150
 x_2_3 obj 0.05
 x_2_3 balance_2 -1
 x_2_3 balance_3 1
 x_2_3 visit_3 1
 x_2_3 link_3_2_3 -1
 x_2_3 link_5_2_3 -1
 x_2_3 cap_distance 110
 x_3_2 obj 0.05
 x_3_2 balance_2 1
 x_3_2 balance_3 -1
 x_3_2 link_5_3_2 -1
 x_3_2 cap_distance 110
 x_2_4 obj 0.01
 x_2_4 balance_2 -1
 x_2_4 balance_4 1
 x_2_4 link_3_2_4 -1
 x_2_4 link_5_2_4 -1
 x_2_4 cap_distance 260
 x_4_2 obj 0.01
 x_4_2 balance_2 1
 x_4_2 balance_4 -1
 x_4_2 link_3_4_2 -1
 x_4_2 link_5_4_2 -1
 x_4_2 cap_distance 260
 x_3_5 obj 0.2
 x_3_5 balance_3 -1
 x_3_5 balance_5 1
 x_3_5 visit_5 1
 x_3_5 link_5_3_5 -1
 x_3_5 cap_distance 130
 x_5_3 obj 0.2
 x_5_3 balance_3 1
 x_5_3 balance_5 -1
 x_5_3 visit_3 1
 x_5_3 link_3_5_3 -1
 x_5_3 cap_distance 130
 x_3_4 obj 0.25
 x_3_4 balance_3 -1
 x_3_4 balance_4 1
 x_3_4 link_5_3_4 -1
 x_3_4 cap_distance 100
 x_4_3 obj 0.25
 x_4_3 balance_3 1
 x_4_3 balance_4 -1
 x_4_3 visit_3 1
 x_4_3 link_3_4_3 -1
 x_4_3 link_5_4_3 -1
 x_4_3 cap_distance 100
 x_5_4 obj 0.02
 x_5_4 balance_4 1
 x_5_4 balance_5 -1
 x_5_4 link_3_5_4 -1
 x_5_4 cap_distance 80
 x_4_5 obj 0.02
 x_4_5 balance_4 -1
 x_4_5 balance_5 1
 x_4_5 visit_5 1
 x_4_5 link_3_4_5 -1
 x_4_5 link_5_4_5 -1
 x_4_5 cap_distance 80
 x_5_6 obj 0.1
 x_5_6 balance_5 -1
 x_5_6 end_6 1
 x_5_6 link_3_5_6 -1
 x_5_6 cap_distance 140
 x_6_5 obj 0.1
 x_6_5 balance_5 1
 x_6_5 end_6 -1
 x_6_5 visit_5 1
 x_6_5 link_3_6_5 -1
 x_6_5 link_5_6_5 -1
 x_6_5 cap_distance 140
 x_4_6 obj 0.03
 x_4_6 balance_4 -1
 x_4_6 end_6 1
 x_4_6 link_3_4_6 -1
 x_4_6 link_5_4_6 -1
 x_4_6 cap_distance 170
 x_6_4 obj 0.03
 x_6_4 balance_4 1
 x_6_4 end_6 -1
 x_6_4 link_3_6_4 -1
 x_6_4 link_5_6_4 -1
 x_6_4 cap_distance 170
 MARKER1 'MARKER' 'INTEND'
 f_3_0_1 link_3_0_1 1
 f_3_0_1 com_3_0 1
 f_3_0_1 com_3_1 -1
 f_3_0_2 link_3_0_2 1
 f_3_0_2 com_3_0 1
 f_3_0_2 com_3_2 -1
 f_3_1_2 link_3_1_2 1
 f_3_1_2 com_3_1 1
 f_3_1_2 com_3_2 -1
 f_3_2_1 link_3_2_1 1
 f_3_2_1 com_3_1 -1
 f_3_2_1 com_3_2 1
 f_3_1_3 link_3_1_3 1
 f_3_1_3 com_3_1 1
 f_3_1_3 com_3_3 -1
 f_3_2_3 link_3_2_3 1
 f_3_2_3 com_3_2 1
 f_3_2_3 com_3_3 -1
 f_3_2_4 link_3_2_4 1
 f_3_2_4 com_3_2 1
 f_3_2_4 com_3_4 -1
 f_3_4_2 link_3_4_2 1
 f_3_4_2 com_3_2 -1
 f_3_4_2 com_3_4 1
 f_3_5_3 link_3_5_3 1
 f_3_5_3 com_3_3 -1
 f_3_5_3 com_3_5 1
 f_3_4_3 link_3_4_3 1
 f_3_4_3 com_3_3 -1
 f_3_4_3 com_3_4 1
 f_3_5_4 link_3_5_4 1
 f_3_5_4 com_3_4 -1
 f_3_5_4 com_3_5 1
 f_3_4_5 link_3_4_5 1
 f_3_4_5 com_3_4 1
 f_3_4_5 com_3_5 -1
 f_3_5_6 link_3_5_6 1
 f_3_5_6 com_3_5 1
 f_3_5_6 com_3_6 -1
 f_3_6_5 link_3_6_5 1
 f_3_6_5 com_3_5 -1
 f_3_6_5 com_3_6 1
 f_3_4_6 link_3_4_6 1
 f_3_4_6 com_3_4 1
 f_3_4_6 com_3_6 -1
 f_3_6_4 link_3_6_4 1
 f_3_6_4 com_3_4 -1
 f_3_6_4 com_3_6 1
 f_5_0_1 link_5_0_1 1
 f_5_0_1 com_5_0 1
 f_5_0_1 com_5_1 -1
 f_5_0_2 link_5_0_2 1
 f_5_0_2 com_5_0 1
 f_5_0_2 com_5_2 -1
 f_5_1_2 link_5_1_2 1
 f_5_1_2 com_5_1 1
 f_5_1_2 com_5_2 -1
 f_5_2_1 link_5_2_1 1
 f_5_2_1 com_5_1 -1
 f_5_2_1 com_5_2 1
 f_5_1_3 link_5_1_3 1
 f_5_1_3 com_5_1 1
 f_5_1_3 com_5_3 -1
 f_5_3_1 link_5_3_1 1
 f_5_3_1 com_5_1 -1
 f_5_3_1 com_5_3 1
 f_5_2_3 link_5_2_3 1
 f_5_2_3 com_5_2 1
 f_5_2_3 com_5_3 -1
 f_5_3_2 link_5_3_2 1
 f_5_3_2 com_5_2 -1
 f_5_3_2 com_5_3 1
 f_5_2_4 link_5_2_4 1
 f_5_2_4 com_5_2 1
 f_5_2_4 com_5_4 -1
 f_5_4_2 link_5_4_2 1
 f_5_4_2 com_5_2 -1
 f_5_4_2 com_5_4 1
 f_5_3_5 link_5_3_5 1
 f_5_3_5 com_5_3 1
 f_5_3_5 com_5_5 -1
 f_5_3_4 link_5_3_4 1
 f_5_3_4 com_5_3 1
 f_5_3_4 com_5_4 -1
 f_5_4_3 link_5_4_3 1
 f_5_4_3 com_5_3 -1
 f_5_4_3 com_5_4 1
 f_5_4_5 link_5_4_5 1
 f_5_4_5 com_5_4 1
 f_5_4_5 com_5_5 -1
 f_5_6_5 link_5_6_5 1
 f_5_6_5 com_5_5 -1
 f_5_6_5 com_5_6 1
 f_5_4_6 link_5_4_6 1
 f_5_4_6 com_5_4 1
 f_5_4_6 com_5_6 -1
 f_5_6_4 link_5_6_4 1
 f_5_6_4 com_5_4 -1
 f_5_6_4 com_5_6 1
RHS
 rhs start_0 -1
 rhs end_6 1
 rhs visit_3 1
 rhs visit_5 1
 rhs com_3_0 1
 rhs com_3_3 -1
 rhs com_5_0 1
 rhs com_5_5 -1
 rhs cap_distance 594
BOUNDS
 BV bnd x_0_1
 BV bnd x_1_0
 BV bnd x_0_2
 BV bnd x_2_0
 BV bnd x_1_2
 BV bnd x_2_1
 BV bnd x_1_3
 BV bnd x_3_1
 BV bnd x_2_3
 BV bnd x_3_2
 BV bnd x_2_4
 BV bnd x_4_2
 BV bnd x_3_5
 BV bnd x_5_3
 BV bnd x_3_4
 BV bnd x_4_3
 BV bnd x_5_4
 BV bnd x_4_5
 BV bnd x_5_6
 BV bnd x_6_5
 BV bnd x_4_6
 BV bnd x_6_4
ENDATA
