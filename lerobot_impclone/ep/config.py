"""Particle-filter settings: the paper's Table pf plus the choices the paper leaves open."""

from dataclasses import asdict, dataclass, fields

RESAMPLING_SCHEMES = ("systematic", "stratified", "multinomial", "residual")
TASK_SPACE_LEVER_ARM = 0.3  # m: the CRANE-X7's reach to the board, joint angle -> tool displacement (PFConfig.task_space)
TRUNCATION_MODES = ("likelihood", "relative", "ess", "none")


@dataclass(frozen=True)
class PFConfig:
    """Settings of the per-DOF EP particle filter (defaults: the paper's Table pf unless marked "ours").

    n_particles: N_p, particles per filter (1000).
    dt: sampling period, s (0.002). The transition is per sample; dt only documents the rate the values assume.
    sigma_theta: sigma_theta, std of the theta_eq random walk per step, rad (0.005).
    sigma_k: sigma_K, std of the K_eq random walk per step, Nm/rad (0.02).
    sigma: observation-noise std of the torque likelihood, Nm (0.1).
    gamma: pull-back base strength, dimensionless per step (0.02).
    beta: pull-back decay rate, rad/Nm (5.0); alpha = gamma / (1 + beta K).
    likelihood_threshold: the paper's "likelihood threshold" (0.8), dimensionless; its meaning depends on
        `truncation` (below).
    resample_interval: resample every this many steps (10).
    k_min: lower bound on K_eq after every update, Nm/rad (0.01).
    k_init_low, k_init_high: initial K_eq drawn log-uniform in [low, high], Nm/rad (ours: 0.1, 10; the range the
        Table-pf settings point to).
    theta_eq_init_std: initial theta_eq drawn normal around the episode's first theta with this std, rad (ours: 0.05).
    resampling: "systematic" (default), "stratified", "multinomial" or "residual".
    truncation: how the paper's "particles are truncated during resampling" is read (ours, the paper is silent):
        "likelihood" (default): at each resampling step, particles whose current-step likelihood
            L = exp(-(K(theta_eq - theta) - tau)^2 / (2 sigma^2)), a value in (0, 1], is below
            `likelihood_threshold` get weight zero before resampling (kept if none would survive);
        "relative": as "likelihood", but the threshold is relative to the best particle's L at that step;
        "ess": no truncation; at each resampling step resample only if ESS < likelihood_threshold * n_particles;
        "none": no truncation, resample at every resampling step.
        The estimate and ESS of a resampling step use the truncated weights.
    """

    n_particles: int = 1000
    dt: float = 0.002
    sigma_theta: float = 0.005
    sigma_k: float = 0.02
    sigma: float = 0.1
    gamma: float = 0.02
    beta: float = 5.0
    likelihood_threshold: float = 0.8
    resample_interval: int = 10
    k_min: float = 0.01
    k_init_low: float = 0.1
    k_init_high: float = 10.0
    theta_eq_init_std: float = 0.05
    resampling: str = "systematic"
    truncation: str = "likelihood"

    def __post_init__(self):
        positive = ("dt", "sigma_theta", "sigma_k", "sigma", "k_min", "k_init_low", "theta_eq_init_std")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"PFConfig.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("n_particles", "resample_interval"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"PFConfig.{name} must be an integer >= 1, got {value!r}")
        if not (self.gamma >= 0 and self.beta >= 0):
            raise ValueError(f"PFConfig.gamma and beta must be >= 0, got {self.gamma!r}, {self.beta!r}")
        if not self.k_init_high >= self.k_init_low:
            raise ValueError(f"PFConfig.k_init_high ({self.k_init_high}) must be >= k_init_low ({self.k_init_low})")
        if not 0 < self.likelihood_threshold <= 1:
            raise ValueError(f"PFConfig.likelihood_threshold must be in (0, 1], got {self.likelihood_threshold!r}")
        if self.resampling not in RESAMPLING_SCHEMES:
            raise ValueError(f"PFConfig.resampling must be one of {RESAMPLING_SCHEMES}, got {self.resampling!r}")
        if self.truncation not in TRUNCATION_MODES:
            raise ValueError(f"PFConfig.truncation must be one of {TRUNCATION_MODES}, got {self.truncation!r}")

    @classmethod
    def task_space(cls) -> "PFConfig":
        """The Table-pf settings for task-space DOFs (x m, F N, K N/m), seen through the lever arm r = 0.3 m.

        A joint turning by dtheta moves a tool r away by r dtheta, and a torque tau is a force tau / r there, so the
        joint settings become: sigma_theta x r (1.5 mm), sigma_k / r^2 (0.22 N/m), sigma / r (0.33 N),
        beta x r^2 (0.45 m/N, keeping alpha = gamma / (1 + beta K) unchanged), k_min / r^2 (0.11 N/m), K_init
        range / r^2 (1.1-111 N/m), theta_eq_init_std x r (1.5 cm); gamma, the threshold and the schedule stay. The
        filter is unchanged by a change of units, so it treats a tool axis of stiffness K as it treats a joint of
        K r^2 (the paper: substituting (x, F) for (theta, tau) "without any other modification"; its numbers are
        for joints). The range covers a hand's light hold of the leader, tens to about a hundred N/m
        (TaskSpaceWipeOperator).
        """
        j, r = cls(), TASK_SPACE_LEVER_ARM
        return cls(**{**asdict(j), "sigma_theta": j.sigma_theta * r, "sigma_k": j.sigma_k / r**2, "sigma": j.sigma / r,
                      "beta": j.beta * r**2, "k_min": j.k_min / r**2, "k_init_low": j.k_init_low / r**2,
                      "k_init_high": j.k_init_high / r**2, "theta_eq_init_std": j.theta_eq_init_std * r})

    def to_dict(self) -> dict:
        """Plain dict of every field (same as dataclasses.asdict), for dataset metadata."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "PFConfig":
        """Inverse of to_dict; unknown keys raise ValueError naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown PFConfig keys: {unknown}")
        return cls(**values)
