# fhc-fit plant model (SI units); see lib/ident/include/fhc/ident/plant_file.h
fhc_plant: 2
source_session: ex
validation_session: ex (last 25 %)
method: oe
verdict: accepted
reasons:
  []
torque_scale: "one overall torque scale is not identifiable from volts and angles; the fixed parameters (fixed: true) come from the rig config, k1 = N*Kt*G/R by default"
robots:
  robot1:
    parameters:
      P1:
        value: 0.1636797940928314
        sigma: 0.0001431717823286054
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.1635624
      p2:
        value: 0.028682154646229047
        sigma: 0.00012354069354394656
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.028622400000000003
      p3:
        value: 0.033379911361263975
        sigma: 0.00015931891590699758
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.033264000000000002
      Jr2:
        value: 0.014247885888261444
        sigma: 8.9984645993901042e-05
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.014169150000000002
      b1:
        value: 0.050000000000000003
        sigma: 0
        unit: N*m*s/rad
        fixed: true
        at_bound: false
        truth: 0.050000000000000003
      b2:
        value: 0.014999999999999999
        sigma: 0
        unit: N*m*s/rad
        fixed: true
        at_bound: false
        truth: 0.014999999999999999
      tc1:
        value: 0.11976928389127182
        sigma: 0.0012256618398673762
        unit: N*m
        fixed: false
        at_bound: false
        truth: 0.12
      tc2:
        value: 0.059787790222087522
        sigma: 0.00038418497865768449
        unit: N*m
        fixed: false
        at_bound: false
        truth: 0.059999999999999998
      k1:
        value: 5.7952293577981644
        sigma: 0
        unit: N*m/V
        fixed: true
        at_bound: false
        truth: 5.7952293577981644
      k2:
        value: 2.8853955631106323
        sigma: 0.012937462866700469
        unit: N*m/V
        fixed: false
        at_bound: false
        truth: 2.8717431192660547
      e1:
        value: 2.1934143198277507
        sigma: 0.00025152127143312299
        unit: V*s/rad
        fixed: false
        at_bound: false
        truth: 2.1933333333333334
      e2:
        value: 1.0869663397732745
        sigma: 0.00016524676901699472
        unit: V*s/rad
        fixed: false
        at_bound: false
        truth: 1.086875
      eta1:
        value: 0.71994591710710698
        sigma: 0.0012411545004863758
        unit: 1
        fixed: false
        at_bound: false
        truth: 0.71999999999999997
      eta2:
        value: 0.74707032623950975
        sigma: 0.001366533078767287
        unit: 1
        fixed: false
        at_bound: false
        truth: 0.75
    structure:
      gear_ratio: [224, 111]
      resistance: [2.1800000000000002, 2.1800000000000002]
      inductance: [0.00024000000000000001, 0.00024000000000000001]
      voltage_limit: [24, 24]
      current_smoothing: [1.0000000000000001e-05, 1.0000000000000001e-05]
      speed_smoothing: [0.050000000000000003, 0.050000000000000003]
      friction_smoothing: [0.001, 0.001]
    correlations:
      - a: p2
        b: p3
        r: 0.94178654633473458
      - a: p2
        b: k2
        r: 0.92318638431659239
    fit:
      condition_number: 9.504310596077671
      equation_error_rms_volts: [0.0076819145458701483, 0.0036275063573392623]
      residual_rms: 0.00019634634851519624
      residual_variance: 0.99688038691680303
      iterations: 4
      noise_floor: 0.00019734856298980063
      noise_floor_mm: 0.079013628478738274
      free_run_rms: 0.00020162509976983807
      free_run_rms_mm: 0.080746087633938188
      free_run_window: 1
      nrmse_fit_percent: [99.892684424725175, 99.859978458654126]
  robot2:
    parameters:
      P1:
        value: 0.16358786877678891
        sigma: 9.5984789060661003e-05
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.1635624
      p2:
        value: 0.028581470212358163
        sigma: 3.5088643450410982e-05
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.028622400000000003
      p3:
        value: 0.033209921621861344
        sigma: 5.2304962932981656e-05
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.033264000000000002
      Jr2:
        value: 0.014146182494689019
        sigma: 3.0671476718608638e-05
        unit: kg*m^2
        fixed: false
        at_bound: false
        truth: 0.014169150000000002
      b1:
        value: 0.050000000000000003
        sigma: 0
        unit: N*m*s/rad
        fixed: true
        at_bound: false
        truth: 0.050000000000000003
      b2:
        value: 0.014999999999999999
        sigma: 0
        unit: N*m*s/rad
        fixed: true
        at_bound: false
        truth: 0.014999999999999999
      tc1:
        value: 0.11967084911298494
        sigma: 0.0010090765744552631
        unit: N*m
        fixed: false
        at_bound: false
        truth: 0.12
      tc2:
        value: 0.06011042266233832
        sigma: 0.00022784372544671334
        unit: N*m
        fixed: false
        at_bound: false
        truth: 0.059999999999999998
      k1:
        value: 5.7952293577981644
        sigma: 0
        unit: N*m/V
        fixed: true
        at_bound: false
        truth: 5.7952293577981644
      k2:
        value: 2.8678177049563645
        sigma: 0.0035087703441590498
        unit: N*m/V
        fixed: false
        at_bound: false
        truth: 2.8717431192660547
      e1:
        value: 2.1933322442287753
        sigma: 0.00025196568877904345
        unit: V*s/rad
        fixed: false
        at_bound: false
        truth: 2.1933333333333334
      e2:
        value: 1.0868324029263212
        sigma: 6.2788042037018244e-05
        unit: V*s/rad
        fixed: false
        at_bound: false
        truth: 1.086875
      eta1:
        value: 0.71932862421158283
        sigma: 0.00075013733681750152
        unit: 1
        fixed: false
        at_bound: false
        truth: 0.71999999999999997
      eta2:
        value: 0.75016288243174545
        sigma: 0.00043234250222051241
        unit: 1
        fixed: false
        at_bound: false
        truth: 0.75
    structure:
      gear_ratio: [224, 111]
      resistance: [2.1800000000000002, 2.1800000000000002]
      inductance: [0.00024000000000000001, 0.00024000000000000001]
      voltage_limit: [24, 24]
      current_smoothing: [1.0000000000000001e-05, 1.0000000000000001e-05]
      speed_smoothing: [0.050000000000000003, 0.050000000000000003]
      friction_smoothing: [0.001, 0.001]
    correlations:
      []
    fit:
      condition_number: 8.6466701180239518
      equation_error_rms_volts: [0.0084411625359307983, 0.0057880390547794284]
      residual_rms: 0.00019607811070270493
      residual_variance: 0.99415847879998076
      iterations: 3
      noise_floor: 0.00019734856298980063
      noise_floor_mm: 0.099505360132938592
      free_run_rms: 0.00019928174468609628
      free_run_rms_mm: 0.10002431869536986
      free_run_window: 1
      nrmse_fit_percent: [99.892728503601788, 99.946744713119656]
