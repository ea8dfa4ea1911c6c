# fea/: TetGen meshing, the linear-elastic solver and the error estimator arrive with
# issues 3 and 4 (see README.md in this folder). Nothing is built here yet.
