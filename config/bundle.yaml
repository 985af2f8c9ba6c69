# Design bundle of aLIGO quad (2005 design model): the design files beside this one were made for the
# suspension and sample rate below. The damping node (at configure) and bring-up
# refuse to run them on a suspension with another fingerprint (a hash of the
# physical parameters and the sample rate; quad_plant_sim.suspension.fingerprint)
# or at a lower rate. Written by quad-design bundle (do not edit).
bundle:
  suspension:
    name: aLIGO quad (2005 design model)
    file: quad_aligo.yaml
    osems: quad_osems.yaml
    stages: [M0, L1, L2, L3]
    modes: 24
  fingerprint: sha256:b3c325dcc1b285ed
  sample_rate_hz: 256.0
  suite_version: 0.1.0
  generated_by: 'quad-design bundle --suspension quad_aligo.yaml --rate 256 (the shipped designs of config/,
    which it reproduces: src/quad_damping/test/test_bundle.py)'
  generated_utc: '2026-12-18'
  design_inputs:
    damped_below_hz: 6.0
    damped_modes: 22
    noise_limits_at_10hz: {L: 1.0e-20, T: 1.0e-17, V: 1.0e-17, R: 1.0e-17, P: 1.0e-17, Y: 1.0e-17}
    loop_delay_s: 0.0039
    phase_margin_deg: 30.0
    modulus_margin: 0.5
    modal_R:
      L: 0.0101
      V: 0.00618
      Y: 0.00127
      TRP: [6.53e-05, 0.00221, 0.00138]
    multimode_inputs_digest: sha256:bf44c01f75a33ed7
    modal_config_digest: sha256:a863654cb1cf26fe
  files: {multimode: multimode_design.yaml, modal: modal_design.yaml, gain_states: gain_states.yaml}
