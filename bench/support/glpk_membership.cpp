#include "glpk_membership.hpp"

#include <vector>

#include <glpk.h>

#include "cfid/common/error.hpp"

namespace cfid::bench {

void GlpkMembership::Deleter::operator()(glp_prob* p) const { glp_delete_prob(p); }

GlpkMembership::GlpkMembership(const SpanForm& span) : problem_(glp_create_prob()) {
  glp_term_out(GLP_OFF);
  glp_prob* lp = problem_.get();
  const int K = static_cast<int>(span.generators.cols());
  glp_add_rows(lp, 6);
  glp_add_cols(lp, K);
  for (int k = 1; k <= K; ++k) glp_set_col_bnds(lp, k, GLP_LO, 0.0, 0.0);
  // GLPK's sparse triplets are 1-based, with entry 0 unused.
  std::vector<int> rows(1), cols(1);
  std::vector<double> values(1);
  for (int i = 0; i < 6; ++i) {
    glp_set_row_bnds(lp, i + 1, GLP_FX, 0.0, 0.0);
    for (int k = 0; k < K; ++k) {
      if (span.generators(i, k) == 0) continue;
      rows.push_back(i + 1);
      cols.push_back(k + 1);
      values.push_back(span.generators(i, k));
    }
  }
  glp_load_matrix(lp, static_cast<int>(values.size()) - 1, rows.data(), cols.data(), values.data());
  glp_adv_basis(lp, 0);
}

GlpkMembership::~GlpkMembership() = default;

bool GlpkMembership::Contains(const Wrench& w) {
  glp_prob* lp = problem_.get();
  for (int i = 0; i < 6; ++i) glp_set_row_bnds(lp, i + 1, GLP_FX, w[i], w[i]);
  glp_smcp parameters;
  glp_init_smcp(&parameters);
  parameters.msg_lev = GLP_MSG_OFF;
  parameters.meth = GLP_DUALP;
  const int code = glp_simplex(lp, &parameters);
  if (code != 0) {  // a singular or ill-conditioned basis: start again from a fresh one
    glp_adv_basis(lp, 0);
    CFID_THROW_UNLESS(glp_simplex(lp, &parameters) == 0, "GLPK's simplex failed");
  }
  return glp_get_status(lp) == GLP_OPT || glp_get_status(lp) == GLP_FEAS;
}

}  // namespace cfid::bench
