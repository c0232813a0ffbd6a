// OpenMP threads inside a rank for the pair passes of pair_style sph/wendland (`threads N`).
// The threads share the rank's atoms and split the rows of the half neighbour list into
// contiguous ranges of about equal pair counts. A pass adds to both atoms of a pair (Newton's
// third law), so thread 0 adds to the pass's own arrays and every other thread to zeroed copies
// of its own; after the rows the threads add the copies back, each over a slice of the atoms,
// in thread order, so a given thread count gives the same answer on every run. One thread is
// the serial code path, unchanged.
#ifndef PIPEBENCH_PAIR_SPH_WENDLAND_THREADS_H
#define PIPEBENCH_PAIR_SPH_WENDLAND_THREADS_H

#include "pair_sph_wendland.h"

#include "atom.h"
#include "neigh_list.h"

#include <algorithm>
#include <cstring>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace LAMMPS_NS {

// rows [ii0, ii1) of thread t of nt: by the pair offsets `first` (CSR over ilist, inum + 1
// entries) where there are any, else equal row counts
inline void thread_rows(int t, int nt, const int *first, int inum, int &ii0, int &ii1)
{
  auto split = [&](int k) -> int {
    if (k <= 0) return 0;
    if (k >= nt) return inum;
    if (!first) return static_cast<int>(static_cast<long long>(inum) * k / nt);
    const long long want = static_cast<long long>(first[inum]) * k / nt;
    return static_cast<int>(std::lower_bound(first, first + inum + 1, want) - first);
  };
  ii0 = split(t);
  ii1 = std::max(ii0, split(t + 1));
}

// body(ii0, ii1, out) runs the rows [ii0, ii1) adding into out[k], which stands for
// targets[k].base (nall rows of targets[k].ncol doubles, contiguous); walls_only: only wall
// atoms' rows receive sums (the mDBC ghost-node sums), so only those are cleared and reduced
template <class Body>
void PairSPHWendland::threaded_rows(const int *first, int ntargets, const SumTarget *targets, Body body)
{
  const int inum = list->inum;
#ifndef _OPENMP
  (void)first;    // a serial build runs one thread (settings() refuses more)
#endif
  if (nthreads <= 1) {
    double *out[MAX_TARGETS];
    for (int k = 0; k < ntargets; k++) out[k] = targets[k].base;
    body(0, inum, out);
    return;
  }
#ifdef _OPENMP
  const int nall = atom->nlocal + atom->nghost;
  const int *type = atom->type;
  const int *wall = is_wall.data();
  size_t offset[MAX_TARGETS + 1] = {0};
  for (int k = 0; k < ntargets; k++) offset[k + 1] = offset[k] + static_cast<size_t>(nall) * targets[k].ncol;
  if ((int)thread_sums.size() < nthreads) thread_sums.resize(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    double *out[MAX_TARGETS];
    if (t == 0) {
      for (int k = 0; k < ntargets; k++) out[k] = targets[k].base;
    } else {
      std::vector<double> &mine = thread_sums[t];
      if (mine.size() < offset[ntargets]) mine.resize(offset[ntargets]);
      for (int k = 0; k < ntargets; k++) {
        out[k] = mine.data() + offset[k];
        const int nc = targets[k].ncol;
        if (!targets[k].walls_only) std::memset(out[k], 0, sizeof(double) * nall * nc);
        else
          for (int i = 0; i < nall; i++)
            if (wall[type[i]]) std::memset(out[k] + static_cast<size_t>(i) * nc, 0, sizeof(double) * nc);
      }
    }
    int ii0, ii1;
    thread_rows(t, nt, first, inum, ii0, ii1);
    body(ii0, ii1, out);
#pragma omp barrier
    const int i0 = static_cast<int>(static_cast<long long>(nall) * t / nt);
    const int i1 = static_cast<int>(static_cast<long long>(nall) * (t + 1) / nt);
    for (int k = 0; k < ntargets; k++) {
      const int nc = targets[k].ncol;
      double *dst = targets[k].base;
      for (int s = 1; s < nt; s++) {
        const double *src = thread_sums[s].data() + offset[k];
        if (!targets[k].walls_only) {
          for (size_t c = static_cast<size_t>(i0) * nc; c < static_cast<size_t>(i1) * nc; c++)
            dst[c] += src[c];
          continue;
        }
        for (int i = i0; i < i1; i++)
          if (wall[type[i]])
            for (int c = 0; c < nc; c++)
              dst[static_cast<size_t>(i) * nc + c] += src[static_cast<size_t>(i) * nc + c];
      }
    }
  }
#endif
}

}    // namespace LAMMPS_NS

#endif
