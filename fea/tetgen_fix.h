// tetgen_fix.h: mesher.cpp calls this so that the linker keeps tetgen_fix.cpp, which replaces
// tetgenmesh::freememory() (TetGen 1.5 frees twice whenever it throws; see tetgen_fix.cpp).
#pragma once

namespace feaprep::fea {
bool tetgen_double_free_fixed();
}  // namespace feaprep::fea
