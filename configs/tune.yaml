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
  # [lower, upper] per shape parameter: h as itself, lengths in multiples of ε. Where a side has
  # a limit of definition or safety the bound sits at it less the finite-difference step
  # (every stencil point x ± fd_step must stay a valid coordinator); the rest are chosen boxes.
  # fhc-tune's report says of every parameter that ends on a bound whether the bound binds
  # (J falls past it) and which of these it is.
  release_ratio: [0.1, 0.92] # h < 1 by definition of the hysteresis band (0.92 + fd_step = 1)
  zero_band: [0.08, 0.41]    # δ < ε/2 (Table 1: both errors "zero" cannot give |e_A| > ε)
  error_slope: [0.09, 2]     # e_i slope s > 0 (0.09 − fd_step > 0)
  band_slope: [0.09, 3]      # e_A slope w > 0 (Fig. 5)
  r_max: [0.1, 3]            # R_max <= 3ε: the safety limit of a robot's reference shift (Fig. 6)
  output_width: [0.09, 3]    # output half-width W > 0 (Fig. 6; W → 0 is a crisp ±R_max)
  # The predictive coordinator's tuned parameters (when the control config's coordinator type
  # is predictive; the others — rate_filter_tau, dwell, lead, fade, r_limit, share_floor — stay
  # at the control config's values). Ratios and the gain as themselves, times in multiples of
  # 10 ms (fd_step 0.08 = 0.8 ms). Every stencil point must be a valid coordinator: times
  # lower − fd_step >= the loop period, engage_ratio upper + fd_step <= 1, and release_ratio's
  # upper + fd_step below engage_ratio's lower − fd_step (release below engage everywhere).
  predictive:
    lookahead: [0.5, 10]        # T in [5, 100] ms (ê = e_A + T·ė_A)
    engage_ratio: [0.5, 0.92]   # κ <= 1: engage by the time ê reaches ε (0.92 + fd_step = 1)
    release_ratio: [0.09, 0.33] # 0 < h_p < κ (0.33 + fd_step < 0.5 − fd_step)
    gain: [0.5, 8]              # K > 0: the wanted shift −K·ê
    response_time: [0.2, 5]     # τ_c in [2, 50] ms
window:
  start: 0  # [s] score from here (the loop always runs from 0)
  end: 0    # [s] stop each run here; 0 = the exercise's duration
solver:
  method: lm                # lm: Levenberg–Marquardt, then a compass polish at fd_step;
                            # compass: derivative-free pattern search (the baseline, --method)
  max_iterations: 30        # Levenberg–Marquardt iterations (each ~2n+1 rollouts per exercise);
                            # Ceres stops earlier once its steps fall below fd_step / 10
  fd_step: 0.08             # central-difference step: h absolute, lengths × ε (0.24 mm at 3 mm)
  threads: 2                # parallel rollouts (the machine's cores)
  function_tolerance: 1e-4  # stop when a step lowers J by less than this fraction; the
                            # convergence check counts a neighbour as lower below J·(1 − this)
  max_polls: 60             # compass search / polish: polls at most (each 2n rollouts per exercise)
  compass_step: 0.5         # compass search: first step (scaled), halved down to fd_step
