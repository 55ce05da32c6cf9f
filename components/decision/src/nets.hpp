#pragma once
// The high-level networks on Eigen, forward and backward written by hand, over one flat
// parameter vector each (for Adam, Polyak averaging and checkpoints).
//
// AttentionNet (IAHRL, DESIGN.md §4): for each ego behaviour i, with identity embeddings,
//   Q = [zeta_i; eta_1..eta_{Nq-1}] W_q,  K = [zeta_i; zeta^1..zeta^m] W_k,  V = [same] W_v,
//   m^i = softmax(Q K^T) V   (missing vehicles masked out of the softmax),
// W_q, W_k, W_v MLPs with two ReLU hidden layers, eta learned seed vectors; the m^i are
// flattened, concatenated and mapped by the linear W_A to n outputs (logits or Q-values).
// MlpNet (H-CtRL): an MLP with two ReLU hidden layers over the current-state stack.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace iahrl::decision {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

// A batch of B observations: n ego-behaviour tokens and m vehicle tokens of D numbers each, a
// validity mask of the vehicles, and the flat state stack (F numbers) for the MLP policy.
struct ObsBatch {
  int B = 0;
  Matrix ego;   // (B*n) x D, row b*n + i
  Matrix veh;   // (B*m) x D, row b*m + j
  Matrix mask;  // B x m, 1 for a vehicle, 0 for padding
  Matrix flat;  // B x F
};

// The arithmetic of a network's forward and backward passes. Parameters, gradients, Adam and
// checkpoints are float64 either way (a checkpoint loads into a net of either precision).
enum class Precision { kFloat64, kFloat32 };
Precision parse_precision(const std::string& name);  // "float64" | "float32"; throws otherwise
const char* precision_name(Precision p);             // the name parse_precision reads
// The graphs' arithmetic where `sac.precision` is not set (decision params.yaml), and the
// in-process evaluation's (iahrl_rollout): float32. Library users (SacConfig) default to float64.
inline constexpr Precision kGraphPrecision = Precision::kFloat32;

class Net {
 public:
  virtual ~Net() = default;
  virtual Vector& params() = 0;
  virtual const Vector& params() const = 0;
  // B x n outputs; keeps what backward() needs.
  virtual Matrix forward(const ObsBatch& x) = 0;
  // Adds d(sum of dout .* outputs)/d(params) of the last forward() to grad.
  virtual void backward(const Matrix& dout, Vector& grad) = 0;
  virtual std::unique_ptr<Net> clone() const = 0;
  // What the parameters mean, for checkpoint compatibility ("attention n=2 m=5 D=12 ...").
  virtual std::string signature() const = 0;
  virtual Precision precision() const = 0;
  // Attention of behaviour i's ego query on vehicle j in sample b of the last forward (0 for
  // an MLP).
  virtual double attention(int b, int i, int j) const = 0;
};

// A ReLU MLP (in -> hidden -> hidden -> out) whose weights live in a parameter vector.
struct MlpLayout {
  int in = 0, hidden = 0, out = 0;
  std::size_t offset = 0;  // of W1 in the parameter vector
  std::size_t size() const;
};

struct AttentionShape {
  int n = 2;   // ego behaviours (= actions)
  int m = 5;   // vehicles
  int D = 12;  // numbers per token: (K+1) points x (x, y)
  int nq = 6;  // query rows: the ego plus nq - 1 seed vectors
  int dq = 24, dv = 24;
  int hidden = 64;
};

std::unique_ptr<Net> make_attention_net(const AttentionShape& shape, uint64_t seed,
                                        Precision precision = Precision::kFloat64);
std::unique_ptr<Net> make_mlp_net(int inputs, int hidden, int outputs, uint64_t seed,
                                  Precision precision = Precision::kFloat64);

}  // namespace iahrl::decision
