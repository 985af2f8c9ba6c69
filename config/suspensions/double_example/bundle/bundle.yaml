# Design bundle of double example (20 kg + 40 kg): the design files beside this one were made for the
# suspension and sample rate below. The damping node (at configure) and bring-up
# refuse to run them on a suspension with another fingerprint (a hash of the
# physical parameters and the sample rate; quad_plant_sim.suspension.fingerprint)
# or at a lower rate. Written by quad-design bundle (do not edit).
bundle:
  suspension:
    name: double example (20 kg + 40 kg)
    file: suspensions/double_example/suspension.yaml
    osems: suspensions/double_example/osems.yaml
    stages: [UM, TM]
    modes: 12
  fingerprint: sha256:24bb7b6b7442ae80
  sample_rate_hz: 256.0
  suite_version: 0.1.0
  generated_by: quad-design bundle --suspension suspensions/double_example/suspension.yaml --rate 256
  generated_utc: '2026-12-18'
  design_inputs:
    damped_below_hz: 10.0
    damped_modes: 12
    noise_limits_at_10hz: {L: 1.0e-14, T: 1.0e-13, V: 1.0e-13, R: 1.0e-12, P: 1.0e-12, Y: 1.0e-12}
    loop_delay_s: 0.0039
    phase_margin_deg: 30.0
    modulus_margin: 0.5
    modal_R:
      L: 0.00518
      V: 0.00915
      Y: 0.00567
      TRP: [0.000169, 4.9e-05, 0.00145]
    multimode_inputs_digest: sha256:8669edd6c80080dc
    modal_config_digest: sha256:5103c11b2ebf9079
  files: {multimode: multimode_design.yaml, modal: modal_design.yaml, gain_states: gain_states.yaml}
