// tetgen_fix.cpp: a fix for TetGen 1.5's failure path (see below). Kept in its own file: it
// must not see any use of ~tetgenmesh(), or the compiler emits the inline original here too.
#include "fea/tetgen_fix.h"

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

// TetGen 1.5's library mode frees its mesh in terminatetetgen() and throws; unwinding then
// runs ~tetgenmesh(), which frees it again: every failure ends in a double free (a crash,
// seen on Debian's libtet 1.5.0). All calls of tetgenmesh::freememory() in libtet.so go
// through the PLT, so this definition replaces the library's: the same deletes as TetGen's
// own (tetgen.h), each pointer reset to NULL afterwards so that the second call does nothing.
// The mesher tests' self-intersection case exercises it.
extern "C" void feaprep_tetgen_freememory(tetgenmesh* m) __asm__("_ZN10tetgenmesh10freememoryEv");
extern "C" __attribute__((used, visibility("default"))) void feaprep_tetgen_freememory(tetgenmesh* m) {
  auto drop = [](auto*& p) {
    delete p;
    p = nullptr;
  };
  auto drop_array = [](auto*& p) {
    delete[] p;
    p = nullptr;
  };
  if (m->bgm) {
    // `delete m->bgm` would run ~tetgenmesh() and emit TetGen's inline freememory() here; its
    // destructor does nothing but call freememory(), so do that and release the memory.
    feaprep_tetgen_freememory(m->bgm);
    ::operator delete(m->bgm);
    m->bgm = nullptr;
  }
  if (m->points) {
    drop(m->points);
    drop_array(m->dummypoint);
  }
  if (m->tetrahedrons) drop(m->tetrahedrons);
  if (m->subfaces) {
    drop(m->subfaces);
    drop(m->subsegs);
  }
  if (m->tet2segpool) {
    drop(m->tet2segpool);
    drop(m->tet2subpool);
  }
  if (m->flippool) {
    drop(m->flippool);
    drop(m->unflipqueue);
  }
  if (m->cavetetlist) {
    drop(m->cavetetlist), drop(m->cavebdrylist), drop(m->caveoldtetlist), drop(m->cavetetvertlist);
  }
  if (m->caveshlist) {
    drop(m->caveshlist), drop(m->caveshbdlist), drop(m->cavesegshlist), drop(m->cavetetshlist);
    drop(m->cavetetseglist), drop(m->caveencshlist), drop(m->caveencseglist);
  }
  if (m->subsegstack) {
    drop(m->subsegstack), drop(m->subfacstack), drop(m->subvertstack);
  }
  if (m->idx2facetlist) {
    drop_array(m->idx2facetlist);
    drop_array(m->facetverticeslist);
  }
  if (m->segmentendpointslist) drop_array(m->segmentendpointslist);
  if (m->highordertable) drop_array(m->highordertable);
}

namespace feaprep::fea {
bool tetgen_double_free_fixed() { return true; }
}  // namespace feaprep::fea
