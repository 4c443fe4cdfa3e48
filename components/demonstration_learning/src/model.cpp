#include "afford/demonstration_learning/model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "afford/common/error.hpp"

namespace afford::demonstration_learning {
namespace {

constexpr int kFileVersion = 1;

// One training datum: its object (document), blob, position, orientation feature.
struct Datum {
  int object = 0;
  Eigen::Matrix2d blob;
  Eigen::Vector3d x;
  int w = 0;
};

// The sufficient statistics of one affordance, updated as data move in and out.
struct Cluster {
  int n = 0;
  Eigen::Vector3d sum_x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_xx = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d sum_b = Eigen::Matrix2d::Zero();
  std::vector<int> orientation_counts;
  void add(const Datum& d, int sign) {
    n += sign;
    sum_x += sign * d.x;
    sum_xx += sign * d.x * d.x.transpose();
    sum_b += sign * d.blob;
    orientation_counts[d.w] += sign;
  }
};

// The predictive parts of eqs. 12-15 for one cluster, computed once per sweep step.
struct Predictive {
  Eigen::Vector3d mean;
  Eigen::Matrix3d covariance;
  Eigen::Matrix2d blob_mean;
  double blob_dof;
};

struct Priors {
  Eigen::Matrix2d Psi0;
  Eigen::Matrix3d Xi;
  Eigen::Vector3d data_mean;  // the empty affordance's position mean (the mean's prior is flat)
};

Predictive predictive(const Cluster& c, const ModelParams& p, const Priors& priors) {
  Predictive out;
  const double n = c.n;
  // Eq. 13 (an empty affordance predicts as one with a single grasp at the data mean).
  const double m = std::max(1.0, n);
  out.mean = c.n > 0 ? Eigen::Vector3d(c.sum_x / n) : priors.data_mean;
  const Eigen::Matrix3d scatter =
      c.n > 0 ? Eigen::Matrix3d(c.sum_xx - n * out.mean * out.mean.transpose()) : Eigen::Matrix3d::Zero();
  const double delta = (m + 1.0) / (m * (m + p.position_dof - 4.0));
  out.covariance = delta * (priors.Xi + scatter);
  // Eq. 15, read as the mean with the prior as one pseudo-observation (see model.hpp).
  out.blob_mean = (priors.Psi0 + c.sum_b) / (n + 1.0);
  out.blob_dof = p.blob_dof + n;
  return out;
}

AffordanceEstimate estimate(const Cluster& c, const ModelParams& p, const Priors& priors) {
  const Predictive pr = predictive(c, p, priors);
  AffordanceEstimate e;
  e.count = c.n;
  e.mean = pr.mean;
  e.covariance = pr.covariance;
  e.blob_mean = pr.blob_mean;
  e.blob_dof = pr.blob_dof;
  for (int k = 0; k < p.orientations; ++k)
    e.orientation.push_back((c.orientation_counts[k] + p.beta) / (c.n + p.orientations * p.beta));  // eq. 12
  return e;
}

int sample_index(const std::vector<double>& log_weights, std::mt19937_64& rng) {
  const double hi = *std::max_element(log_weights.begin(), log_weights.end());
  double total = 0.0;
  std::vector<double> w(log_weights.size());
  for (std::size_t i = 0; i < w.size(); ++i) total += w[i] = std::exp(log_weights[i] - hi);
  double u = std::uniform_real_distribution<double>(0.0, total)(rng);
  for (std::size_t i = 0; i < w.size(); ++i)
    if ((u -= w[i]) <= 0.0) return static_cast<int>(i);
  return static_cast<int>(w.size()) - 1;
}

nlohmann::json to_json(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) j.push_back(m(r, c));
  return j;
}

template <class Matrix>
Matrix matrix_from(const nlohmann::json& j, const std::string& where) {
  Matrix m;
  require_input(j.is_array() && j.size() == static_cast<std::size_t>(m.size()),
                where + ": expected " + std::to_string(m.size()) + " numbers");
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) m(r, c) = j.at(r * m.cols() + c).template get<double>();
  require_input(m.allFinite(), where + ": not finite");
  return m;
}

// The parameters by their visit(): one JSON field per parameter, written and read alike.
struct JsonWriter {
  nlohmann::json& j;
  template <class T>
  void operator()(const char* key, const T& value, const char*) {
    j[key] = value;
  }
};
struct JsonReader {
  const nlohmann::json& j;
  template <class T>
  void operator()(const char* key, T& value, const char*) {
    value = j.at(key).get<T>();
  }
};

// The training data by object (documents), and the priors it sets (the mean position, the mean
// blob when blob_prior is 0).
struct TrainingData {
  std::vector<std::string> objects;
  std::vector<Datum> data;
  Priors priors;
};

TrainingData training_data(const std::vector<Demonstration>& input, const ModelParams& params,
                           const OrientationMixture& orientations) {
  TrainingData out;
  std::map<std::string, int> object_index;
  out.priors.data_mean.setZero();
  Eigen::Matrix2d mean_blob = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < input.size(); ++i) {
    Demonstration d = input[i];
    validate(d, "demonstration " + std::to_string(i));
    auto [it, inserted] = object_index.emplace(d.object_id, static_cast<int>(out.objects.size()));
    if (inserted) out.objects.push_back(d.object_id);
    out.data.push_back({it->second, d.blob, d.hand_position, orientations.feature(d.hand_orientation)});
    out.priors.data_mean += d.hand_position;
    mean_blob += d.blob;
  }
  const double n = static_cast<double>(out.data.size());
  out.priors.data_mean /= n;
  out.priors.Psi0 = params.blob_prior > 0 ? Eigen::Matrix2d(params.blob_prior * Eigen::Matrix2d::Identity())
                                          : Eigen::Matrix2d(mean_blob / n);
  out.priors.Xi = params.position_prior * params.position_prior * Eigen::Matrix3d::Identity();
  return out;
}

// One collapsed Gibbs chain (eqs. 10-15): its posterior samples and its score, the mean over
// them of sum_i log p(z_i | z_-i, D) (unnormalized eq. 10 at the drawn labels).
class GibbsChain {
 public:
  GibbsChain(const TrainingData& t, const ModelParams& params, int chain)
      : t_(t),
        params_(params),
        A_(params.affordances),
        M_(static_cast<int>(t.objects.size())),
        rng_(params.seed + 7919 * static_cast<std::uint64_t>(chain)),
        clusters_(A_),
        object_counts_(M_, std::vector<int>(A_, 0)),
        object_sizes_(M_, 0),
        z_(t.data.size(), -1),
        log_p_(A_) {
    for (auto& c : clusters_) c.orientation_counts.assign(params.orientations, 0);
  }

  // Sequential initialization: the data in random order, each drawn from eq. 10 given those
  // placed before it (a far better start than uniform labels, which leaves the chain merging
  // affordances it cannot split again one datum at a time).
  void initialize() {
    std::vector<std::size_t> order(t_.data.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng_);
    for (std::size_t i : order) {
      ++object_sizes_[t_.data[i].object];
      conditional(i);
      place(i, sample_index(log_p_, rng_));
    }
  }

  // One sweep over every datum; the sum of log p of the labels drawn.
  double sweep() {
    double log_likelihood = 0.0;
    for (std::size_t i = 0; i < t_.data.size(); ++i) {
      clusters_[z_[i]].add(t_.data[i], -1);
      --object_counts_[t_.data[i].object][z_[i]];
      conditional(i);
      const int j = sample_index(log_p_, rng_);
      log_likelihood += log_p_[j];
      place(i, j);
    }
    return log_likelihood;
  }

  PosteriorSample sample() const {
    PosteriorSample s;
    for (const auto& c : clusters_) s.affordances.push_back(estimate(c, params_, t_.priors));
    for (int m = 0; m < M_; ++m) {
      std::vector<double> theta(A_);
      for (int j = 0; j < A_; ++j)
        theta[j] = (object_counts_[m][j] + params_.alpha) / (object_sizes_[m] + A_ * params_.alpha);
      s.theta.push_back(theta);
    }
    s.assignment = z_;
    return s;
  }

  int used_affordances() const {
    int n = 0;
    for (const auto& c : clusters_) n += c.n > 0;
    return n;
  }

 private:
  // Eq. 10 for datum i given the others (which must not include i).
  void conditional(std::size_t i) {
    const Datum& d = t_.data[i];
    for (int j = 0; j < A_; ++j) {
      const Cluster& c = clusters_[j];
      const Predictive pr = predictive(c, params_, t_.priors);
      // Eqs. 11 (numerator; its denominator is the same for every j), 12, 13 and 14.
      log_p_[j] =
          std::log(object_counts_[d.object][j] + params_.alpha) +
          std::log((c.orientation_counts[d.w] + params_.beta) / (c.n + params_.orientations * params_.beta)) +
          log_normal_3(d.x, pr.mean, pr.covariance) +
          log_inverse_wishart_2(d.blob, pr.blob_mean, pr.blob_dof);
    }
  }
  void place(std::size_t i, int j) {
    z_[i] = j;
    clusters_[j].add(t_.data[i], +1);
    ++object_counts_[t_.data[i].object][j];
  }

  const TrainingData& t_;
  const ModelParams& params_;
  const int A_, M_;
  std::mt19937_64 rng_;
  std::vector<Cluster> clusters_;
  std::vector<std::vector<int>> object_counts_;  // n^O_jl
  std::vector<int> object_sizes_;
  std::vector<int> z_;
  std::vector<double> log_p_;
};

}  // namespace

Model Model::train(const std::vector<Demonstration>& input, const ModelParams& params,
                   const std::function<void(const TrainingProgress&)>& progress,
                   const OrientationMixture* canonical) {
  params.validate();
  require_input(input.size() >= 2 && input.size() >= static_cast<std::size_t>(params.orientations),
                "model: " + std::to_string(input.size()) +
                    " demonstrations are too few (need at least 2 and Q = " +
                    std::to_string(params.orientations) + ")");
  Model model;
  model.params_ = params;
  // Canonical orientations (III-C) from the training hand orientations.
  if (canonical) {
    require_input(static_cast<int>(canonical->components.size()) == params.orientations,
                  "model: the canonical orientations given have " +
                      std::to_string(canonical->components.size()) +
                      " components, not Q = " + std::to_string(params.orientations));
    model.orientations_ = *canonical;
  } else {
    std::vector<Eigen::Quaterniond> quaternions;
    for (const auto& d : input) quaternions.push_back(d.hand_orientation);
    MixtureParams mp;
    mp.components = params.orientations;
    mp.seed = params.seed;
    model.orientations_ = fit_orientation_mixture(quaternions, mp);
  }
  const TrainingData data = training_data(input, params, model.orientations_);
  model.objects_ = data.objects;
  const int sweeps = params.burn_in + params.lag * params.samples;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int chain = 0; chain < params.chains; ++chain) {
    GibbsChain gibbs(data, params, chain);
    gibbs.initialize();
    std::vector<PosteriorSample> samples;
    double score = 0.0;
    for (int sweep = 1; sweep <= sweeps; ++sweep) {
      const double log_likelihood = gibbs.sweep();
      if (sweep > params.burn_in && (sweep - params.burn_in) % params.lag == 0) {
        samples.push_back(gibbs.sample());
        score += log_likelihood / params.samples;
      }
      if (progress) progress({chain, params.chains, sweep, sweeps, gibbs.used_affordances(), log_likelihood});
    }
    // The chain that explains the data best is kept.
    if (score > best_score) {
      best_score = score;
      model.samples_ = std::move(samples);
      model.chain_score_ = score;
      model.chain_ = chain;
    }
  }
  return model;
}

void ModelParams::validate() const {
  require_input(affordances >= 1 && affordances <= 1000, "model: affordances must be in [1, 1000]");
  require_input(orientations >= 1 && orientations <= 100, "model: orientations must be in [1, 100]");
  require_input(alpha > 0 && beta > 0, "model: alpha and beta must be positive");
  require_input(blob_dof > 3.0, "model: blob_dof (u0) must be > 3, got " + std::to_string(blob_dof));
  require_input(position_dof > 4.0,
                "model: position_dof (nu) must be > 4, got " + std::to_string(position_dof));
  require_input(position_prior > 0 && blob_prior >= 0, "model: position_prior must be > 0, blob_prior >= 0");
  require_input(burn_in >= 0 && lag >= 1 && samples >= 1, "model: burn_in >= 0, lag >= 1, samples >= 1");
  require_input(chains >= 1 && chains <= 100, "model: chains must be in [1, 100]");
}

double log_inverse_wishart_2(const Eigen::Matrix2d& b, const Eigen::Matrix2d& mean, double u) {
  // Eq. 20 with k = 2 and scale psi = mean (u - k - 1).
  const Eigen::Matrix2d psi = mean * (u - 3.0);
  const double log_K =
      u * std::log(2.0) + 0.5 * std::log(M_PI) + std::lgamma(0.5 * u) + std::lgamma(0.5 * (u - 1.0));
  return -log_K + 0.5 * u * std::log(psi.determinant()) - 0.5 * (u + 3.0) * std::log(b.determinant()) -
         0.5 * (psi * b.inverse()).trace();
}

double log_normal_3(const Eigen::Vector3d& x, const Eigen::Vector3d& mean,
                    const Eigen::Matrix3d& covariance) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  const Eigen::Vector3d y = llt.matrixL().solve(x - mean);
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return -0.5 * (3.0 * std::log(2.0 * M_PI) + log_det + y.squaredNorm());
}

double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b) {
  AFFORD_DEMAND(a.size() == b.size());
  std::map<std::pair<int, int>, double> table;
  std::map<int, double> rows, cols;
  for (std::size_t i = 0; i < a.size(); ++i) {
    table[{a[i], b[i]}] += 1;
    rows[a[i]] += 1;
    cols[b[i]] += 1;
  }
  const auto pairs = [](double n) { return n * (n - 1) / 2; };
  double index = 0, sum_rows = 0, sum_cols = 0;
  for (const auto& [k, n] : table) index += pairs(n);
  for (const auto& [k, n] : rows) sum_rows += pairs(n);
  for (const auto& [k, n] : cols) sum_cols += pairs(n);
  const double expected = sum_rows * sum_cols / pairs(static_cast<double>(a.size()));
  const double max_index = 0.5 * (sum_rows + sum_cols);
  if (max_index == expected) return 1.0;  // both labelings trivial
  return (index - expected) / (max_index - expected);
}

std::vector<double> Model::affordance_posterior(const Eigen::Matrix2d& blob, std::size_t s,
                                                bool average_prior) const {
  AFFORD_DEMAND(s < samples_.size());
  const PosteriorSample& sample = samples_[s];
  const std::size_t A = sample.affordances.size();
  std::vector<double> log_w(A, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < A; ++i) {
    const AffordanceEstimate& a = sample.affordances[i];
    if (a.count == 0) continue;  // not a learned affordance
    double prior = 0.0;          // eq. 17: uniform
    if (average_prior) {         // eq. 18: the mean theta over the training objects
      double mean = 0.0;
      for (const auto& theta : sample.theta) mean += theta[i];
      prior = std::log(mean / sample.theta.size());
    }
    log_w[i] = prior + log_inverse_wishart_2(blob, a.blob_mean, a.blob_dof);
  }
  const double hi = *std::max_element(log_w.begin(), log_w.end());
  std::vector<double> p(A);
  double total = 0.0;
  for (std::size_t i = 0; i < A; ++i) total += p[i] = std::exp(log_w[i] - hi);
  for (auto& v : p) v /= total;
  return p;
}

std::vector<GraspCandidate> Model::propose(const Eigen::Matrix2d& blob, int n, std::mt19937_64& rng,
                                           bool average_prior) const {
  require_input(!samples_.empty(), "model: not trained (no posterior samples)");
  require_input(blob.allFinite() && blob(0, 0) > 0 && blob.determinant() > 0,
                "propose: the blob feature is not positive definite");
  std::vector<GraspCandidate> out;
  for (int k = 0; k < n; ++k) {
    const std::size_t s = static_cast<std::size_t>(k) % samples_.size();
    const auto posterior = affordance_posterior(blob, s, average_prior);
    const int z = std::discrete_distribution<int>(posterior.begin(), posterior.end())(rng);
    const AffordanceEstimate& a = samples_[s].affordances[z];
    const int w = std::discrete_distribution<int>(a.orientation.begin(), a.orientation.end())(rng);
    const Eigen::LLT<Eigen::Matrix3d> llt(a.covariance);
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::Vector3d e(g(rng), g(rng), g(rng));
    GraspCandidate c;
    c.position = a.mean + llt.matrixL() * e;
    c.orientation = orientations_.components[w].mode;
    c.affordance = z;
    c.sample = static_cast<int>(s);
    out.push_back(c);
  }
  return out;
}

double Model::predictive_log_likelihood(const Demonstration& d) const {
  require_input(!samples_.empty(), "model: not trained (no posterior samples)");
  const int w = orientations_.feature(d.hand_orientation);
  double log_sum = -std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < samples_.size(); ++s) {
    const auto posterior = affordance_posterior(d.blob, s);
    for (std::size_t i = 0; i < posterior.size(); ++i) {
      if (posterior[i] <= 0.0) continue;
      const AffordanceEstimate& a = samples_[s].affordances[i];
      const double v = std::log(posterior[i]) + std::log(a.orientation[w]) +
                       log_normal_3(d.hand_position, a.mean, a.covariance);
      const double hi = std::max(log_sum, v);
      log_sum = hi + std::log(std::exp(log_sum - hi) + std::exp(v - hi));
    }
  }
  return log_sum - std::log(static_cast<double>(samples_.size()));
}

void Model::save(const std::string& path) const {
  nlohmann::json j;
  j["format"] = "afford_grasp_affordance_model";
  j["version"] = kFileVersion;
  JsonWriter writer{j["params"]};
  const_cast<ModelParams&>(params_).visit(writer);  // visit() only reads through a writer
  j["objects"] = objects_;
  for (std::size_t k = 0; k < orientations_.components.size(); ++k) {
    const auto& c = orientations_.components[k];
    j["orientations"].push_back({{"mode_xyzw", {c.mode.x(), c.mode.y(), c.mode.z(), c.mode.w()}},
                                 {"kappa", c.kappa},
                                 {"weight", orientations_.weights[k]}});
  }
  for (const auto& s : samples_) {
    nlohmann::json js;
    for (const auto& a : s.affordances) {
      js["affordances"].push_back({{"count", a.count},
                                   {"mean", to_json(a.mean)},
                                   {"covariance", to_json(a.covariance)},
                                   {"blob_mean", to_json(a.blob_mean)},
                                   {"blob_dof", a.blob_dof},
                                   {"orientation", a.orientation}});
    }
    js["theta"] = s.theta;
    js["assignment"] = s.assignment;
    j["samples"].push_back(js);
  }
  std::ofstream out(path);
  require_input(out.good(), "cannot write model file '" + path + "'");
  out << j.dump(1) << "\n";
  require_input(out.good(), "writing model file '" + path + "' failed");
}

Model Model::load(const std::string& path) {
  std::ifstream in(path);
  require_input(in.good(), "cannot open model file '" + path + "'");
  const std::string where = "model file '" + path + "'";
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InvalidInput(where + " is not valid JSON: " + e.what());
  }
  try {
    require_input(j.value("format", "") == "afford_grasp_affordance_model",
                  where + " is not a grasp affordance model");
    require_input(j.at("version").get<int>() == kFileVersion,
                  where + " has version " + std::to_string(j.at("version").get<int>()) +
                      "; this build reads " + std::to_string(kFileVersion));
    Model m;
    const auto& p = j.at("params");
    JsonReader reader{p};
    m.params_.visit(reader);
    m.params_.validate();
    m.objects_ = j.at("objects").get<std::vector<std::string>>();
    for (const auto& c : j.at("orientations")) {
      const auto q = c.at("mode_xyzw").get<std::vector<double>>();
      require_input(q.size() == 4, where + ": orientations.mode_xyzw needs 4 numbers");
      DimrothWatson dw;
      dw.mode = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
      dw.kappa = c.at("kappa");
      m.orientations_.components.push_back(dw);
      m.orientations_.weights.push_back(c.at("weight"));
    }
    require_input(static_cast<int>(m.orientations_.components.size()) == m.params_.orientations,
                  where + ": " + std::to_string(m.orientations_.components.size()) +
                      " orientations, params say " + std::to_string(m.params_.orientations));
    for (const auto& js : j.at("samples")) {
      PosteriorSample s;
      for (const auto& a : js.at("affordances")) {
        AffordanceEstimate e;
        e.count = a.at("count");
        e.mean = matrix_from<Eigen::Vector3d>(a.at("mean"), where + ": affordance mean");
        e.covariance = matrix_from<Eigen::Matrix3d>(a.at("covariance"), where + ": affordance covariance");
        e.blob_mean = matrix_from<Eigen::Matrix2d>(a.at("blob_mean"), where + ": affordance blob_mean");
        e.blob_dof = a.at("blob_dof");
        e.orientation = a.at("orientation").get<std::vector<double>>();
        require_input(static_cast<int>(e.orientation.size()) == m.params_.orientations,
                      where + ": an affordance's orientation table has the wrong size");
        require_input(e.covariance.llt().info() == Eigen::Success,
                      where + ": an affordance covariance is not SPD");
        s.affordances.push_back(e);
      }
      require_input(static_cast<int>(s.affordances.size()) == m.params_.affordances,
                    where + ": a sample has the wrong number of affordances");
      s.theta = js.at("theta").get<std::vector<std::vector<double>>>();
      s.assignment = js.at("assignment").get<std::vector<int>>();
      m.samples_.push_back(std::move(s));
    }
    require_input(!m.samples_.empty(), where + ": no samples");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": missing or mistyped field: " + e.what());
  }
}

}  // namespace afford::demonstration_learning
