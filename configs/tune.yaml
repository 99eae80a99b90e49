# fhc-tune's settings (issue 9; lib/tune/include/fhc/tune/objective.h). Every key is optional.
# The objective per exercise, over the scored window, is
#   J = outside·∫Σ max(0, |e_A| − ε)² dt + tracking·∫Σ e_i² dt + effort·∫Σ (R1² + R2²) dt
# with every integral in m²·s (the report shows mm²·s). ε itself is never tuned.
weights:
  # [1] Tolerance violation (eq. 5) dominates: 1 mm outside ε for 0.1 s costs as much as
  # 1 mm of tracking error on all four cuff coordinates for 2.5 s.
  outside: 100
  # [1] Tracking error of both cuffs, both axes (eq. 1).
  tracking: 1
  # [1] Compensation effort: a small price on R so equally good shapes prefer the gentler one.
  effort: 0.1
bounds:
  # [lower, upper] per shape parameter: h as itself, lengths in multiples of ε.
  release_ratio: [0.1, 0.9]  # below 0.1 the switch hardly releases, above 0.9 it chatters
  zero_band: [0.08, 0.4]     # δ < ε/2 (Table 1: both errors "zero" cannot give |e_A| > ε)
  error_slope: [0.1, 2]      # e_i slope s
  band_slope: [0.1, 3]       # e_A slope w (Fig. 5)
  r_max: [0.1, 3]            # R_max (Fig. 6)
  output_width: [0.1, 3]     # output half-width W (Fig. 6)
window:
  start: 0  # [s] score from here (the loop always runs from 0)
  end: 0    # [s] stop each run here; 0 = the exercise's duration
solver:
  max_iterations: 8         # Levenberg–Marquardt iterations (each ~2n+1 rollouts per exercise)
  fd_step: 0.08             # central-difference step: h absolute, lengths × ε (0.24 mm at 3 mm)
  threads: 2                # parallel rollouts (the machine's cores)
  function_tolerance: 1e-4  # stop when a step lowers J by less than this fraction
