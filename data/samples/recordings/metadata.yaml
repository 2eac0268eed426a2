format: cracklib-csv-recordings/1
sample_rate_hz: 400.0
time_unit: s
recordings:
- file: panda-crack-0000.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-1
  surface_kind: crack
  scan_start_m:
  - 0.5385184695849985
  - -0.007120288936331164
  - 0.0044
  scan_end_m:
  - 0.5225546192925264
  - 0.018279622162716832
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0000
  label: crack
  tile_id: crack-simple-1
  session: 0
  tile_pose:
    centre_m:
    - 0.5082177012392872
    - -0.02302132862361297
    yaw_rad: -2.8841484100105235
  truth:
    kind: crack
    branch: 0
    width_m: 0.0018380607532582
    crossing_uv_m:
    - 0.033634604475567036
    - 0.08447581924562986
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.013569005534725943
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5601
- file: panda-crack-0001.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-1
  surface_kind: crack
  scan_start_m:
  - 0.5227645292351842
  - -0.016687886451061944
  - 0.0044
  scan_end_m:
  - 0.5100632382672698
  - 0.010490730286152158
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0001
  label: crack
  tile_id: crack-simple-1
  session: 0
  tile_pose:
    centre_m:
    - 0.5082177012392872
    - -0.02302132862361297
    yaw_rad: -2.8841484100105235
  truth:
    kind: crack
    branch: 0
    width_m: 0.0018380607532582
    crossing_uv_m:
    - 0.049501403377089186
    - 0.07967934465365585
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.012857142857142857
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-crack-0002.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-2
  surface_kind: crack
  scan_start_m:
  - 0.4661004557407705
  - -0.05449833946383918
  - 0.0044
  scan_end_m:
  - 0.4626369019116995
  - -0.02469894693860258
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0002
  label: crack
  tile_id: crack-simple-2
  session: 1
  tile_pose:
    centre_m:
    - 0.47285307536949933
    - -0.04565310761662037
    yaw_rad: -1.6350004114576628
  truth:
    kind: crack
    branch: 0
    width_m: 0.003054892811070733
    crossing_uv_m:
    - 0.05700236879232816
    - 0.07135536984914392
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.04428571428571428
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-crack-0003.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-2
  surface_kind: crack
  scan_start_m:
  - 0.4889976664813253
  - -0.0478348389610212
  - 0.0044
  scan_end_m:
  - 0.4774509965532155
  - -0.0201459528589895
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0003
  label: crack
  tile_id: crack-simple-2
  session: 1
  tile_pose:
    centre_m:
    - 0.47285307536949933
    - -0.04565310761662037
    yaw_rad: -1.6350004114576628
  truth:
    kind: crack
    branch: 0
    width_m: 0.003054892811070733
    crossing_uv_m:
    - 0.05019589821892283
    - 0.05289839191618467
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.04928571428571429
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-crack-0004.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-3
  surface_kind: crack
  scan_start_m:
  - 0.5405972626587819
  - -0.05444616745087449
  - 0.0044
  scan_end_m:
  - 0.5236838822637305
  - -0.029668403959948037
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0004
  label: crack
  tile_id: crack-simple-3
  session: 2
  tile_pose:
    centre_m:
    - 0.506998215138368
    - -0.03831743683474469
    yaw_rad: -0.8746166133407036
  truth:
    kind: crack
    branch: 0
    width_m: 0.003535722375384122
    crossing_uv_m:
    - 0.08149314682813846
    - 0.04560665885942058
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.057678571428571426
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-crack-0005.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-simple-3
  surface_kind: crack
  scan_start_m:
  - 0.5110302519052611
  - -0.03747291951684461
  - 0.0044
  scan_end_m:
  - 0.5265567287654505
  - -0.06314252248046687
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0005
  label: crack
  tile_id: crack-simple-3
  session: 2
  tile_pose:
    centre_m:
    - 0.506998215138368
    - -0.03831743683474469
    yaw_rad: -0.8746166133407036
  truth:
    kind: crack
    branch: 0
    width_m: 0.003535722375384122
    crossing_uv_m:
    - 0.07926432215005355
    - 0.06113877476028566
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0578468130690948
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5601
- file: panda-crack-0006.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-y-1
  surface_kind: crack
  scan_start_m:
  - 0.5438150840856371
  - 0.023376569942314903
  - 0.0044
  scan_end_m:
  - 0.5138796225216044
  - 0.021409810946321422
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0006
  label: crack
  tile_id: crack-y-1
  session: 3
  tile_pose:
    centre_m:
    - 0.5232528284673154
    - 0.04628090063351138
    yaw_rad: -1.099361124822543
  truth:
    kind: crack
    branch: 2
    width_m: 0.003504860541596618
    crossing_uv_m:
    - 0.08632281594571463
    - 0.06836471198299868
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.05891805034815212
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5601
- file: panda-crack-0007.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-y-1
  surface_kind: crack
  scan_start_m:
  - 0.5006424796523457
  - 0.06806032186135769
  - 0.0044
  scan_end_m:
  - 0.52872974476007
  - 0.07860098307251578
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0007
  label: crack
  tile_id: crack-y-1
  session: 3
  tile_pose:
    centre_m:
    - 0.5232528284673154
    - 0.04628090063351138
    yaw_rad: -1.099361124822543
  truth:
    kind: crack
    branch: 0
    width_m: 0.004286736614635214
    crossing_uv_m:
    - 0.034510199670757774
    - 0.05784717512930312
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 0.9907142857142858
    groove_fraction: 0.07964285714285714
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-crack-0008.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-y-2
  surface_kind: crack
  scan_start_m:
  - 0.5035974668050525
  - 6.827269576901475e-05
  - 0.0044
  scan_end_m:
  - 0.4741436765300555
  - 0.005766889934757554
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0008
  label: crack
  tile_id: crack-y-2
  session: 4
  tile_pose:
    centre_m:
    - 0.4941148937663431
    - 0.008501048962356969
    yaw_rad: -2.5432755530409286
  truth:
    kind: crack
    branch: 0
    width_m: 0.0016617045078637072
    crossing_uv_m:
    - 0.06997820634489942
    - 0.060840344883689314
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0021424745581146223
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5601
- file: panda-crack-0009.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-crack-y-2
  surface_kind: crack
  scan_start_m:
  - 0.47161175415607626
  - -0.006484559299532733
  - 0.0044
  scan_end_m:
  - 0.500537529344721
  - -0.014440659458277827
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-crack-0009
  label: crack
  tile_id: crack-y-2
  session: 4
  tile_pose:
    centre_m:
    - 0.4941148937663431
    - 0.008501048962356969
    yaw_rad: -2.5432755530409286
  truth:
    kind: crack
    branch: 0
    width_m: 0.0016617045078637072
    crossing_uv_m:
    - 0.07982486917882196
    - 0.05135931339186272
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.002857142857142857
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5600
- file: panda-no_crack-0000.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-1
  surface_kind: bumpy
  scan_start_m:
  - 0.45889154787865377
  - 0.031633252248181
  - 0.0044
  scan_end_m:
  - 0.4329329536178476
  - 0.01659492175564151
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0000
  label: no_crack
  tile_id: bumpy-1
  session: 0
  tile_pose:
    centre_m:
    - 0.47567202796715646
    - 0.04422082187864816
    yaw_rad: 1.3325403682733974
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.692619249737964
    normal_force_p98_n: 3.4000658130310093
    n_contact_samples: 5601
- file: panda-no_crack-0001.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-1
  surface_kind: bumpy
  scan_start_m:
  - 0.44564674013262395
  - 0.08300813183119292
  - 0.0044
  scan_end_m:
  - 0.4290838441308745
  - 0.05799472590486545
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0001
  label: no_crack
  tile_id: bumpy-1
  session: 0
  tile_pose:
    centre_m:
    - 0.47567202796715646
    - 0.04422082187864816
    yaw_rad: 1.3325403682733974
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 3.968330641067483
    normal_force_p98_n: 4.658359868169094
    n_contact_samples: 5601
- file: panda-no_crack-0002.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-1
  surface_kind: bumpy
  scan_start_m:
  - 0.43629912181220104
  - 0.056027658046770484
  - 0.0044
  scan_end_m:
  - 0.466145086548188
  - 0.05906383804443589
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0002
  label: no_crack
  tile_id: bumpy-1
  session: 0
  tile_pose:
    centre_m:
    - 0.47567202796715646
    - 0.04422082187864816
    yaw_rad: 1.3325403682733974
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 3.5474313608907986
    normal_force_p98_n: 5.185126121150356
    n_contact_samples: 5600
- file: panda-no_crack-0003.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-2
  surface_kind: bumpy
  scan_start_m:
  - 0.42497953395112764
  - 0.0052803235954121605
  - 0.0044
  scan_end_m:
  - 0.45270194626484345
  - -0.006185619693665184
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0003
  label: no_crack
  tile_id: bumpy-2
  session: 1
  tile_pose:
    centre_m:
    - 0.4725222619422226
    - -0.03958462153780129
    yaw_rad: 0.09395089516915389
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.404238556130197
    normal_force_p98_n: 2.424064558290042
    n_contact_samples: 5600
- file: panda-no_crack-0004.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-2
  surface_kind: bumpy
  scan_start_m:
  - 0.450986497998157
  - -0.06877878706260446
  - 0.0044
  scan_end_m:
  - 0.4809062626003065
  - -0.06658614341806002
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0004
  label: no_crack
  tile_id: bumpy-2
  session: 1
  tile_pose:
    centre_m:
    - 0.4725222619422226
    - -0.03958462153780129
    yaw_rad: 0.09395089516915389
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.9578910588810308
    normal_force_p98_n: 3.9967890831078448
    n_contact_samples: 5600
- file: panda-no_crack-0005.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-2
  surface_kind: bumpy
  scan_start_m:
  - 0.4826256029491234
  - -0.003297816390429864
  - 0.0044
  scan_end_m:
  - 0.46383394744842743
  - -0.026683146910718936
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0005
  label: no_crack
  tile_id: bumpy-2
  session: 1
  tile_pose:
    centre_m:
    - 0.4725222619422226
    - -0.03958462153780129
    yaw_rad: 0.09395089516915389
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.404934272378351
    normal_force_p98_n: 2.4636366776382586
    n_contact_samples: 5600
- file: panda-no_crack-0006.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-3
  surface_kind: bumpy
  scan_start_m:
  - 0.5292529882223845
  - -0.04479219518039644
  - 0.0044
  scan_end_m:
  - 0.5481853127340299
  - -0.021520601152789483
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0006
  label: no_crack
  tile_id: bumpy-3
  session: 2
  tile_pose:
    centre_m:
    - 0.5264621043731719
    - -0.007644266936394438
    yaw_rad: -0.7436205910455107
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 3.591652585421005
    normal_force_p98_n: 6.685652801237454
    n_contact_samples: 5601
- file: panda-no_crack-0007.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-3
  surface_kind: bumpy
  scan_start_m:
  - 0.5397386927086831
  - -0.0009983306899608822
  - 0.0044
  scan_end_m:
  - 0.5684848601762716
  - -0.009580746196411019
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0007
  label: no_crack
  tile_id: bumpy-3
  session: 2
  tile_pose:
    centre_m:
    - 0.5264621043731719
    - -0.007644266936394438
    yaw_rad: -0.7436205910455107
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.413213469462846
    normal_force_p98_n: 3.691197188282105
    n_contact_samples: 5600
- file: panda-no_crack-0008.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-bumpy-3
  surface_kind: bumpy
  scan_start_m:
  - 0.5500445722265811
  - -0.014790703380280934
  - 0.0044
  scan_end_m:
  - 0.5204921438410391
  - -0.01995345231059089
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0008
  label: no_crack
  tile_id: bumpy-3
  session: 2
  tile_pose:
    centre_m:
    - 0.5264621043731719
    - -0.007644266936394438
    yaw_rad: -0.7436205910455107
  truth:
    kind: bumpy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.4977270596414622
    normal_force_p98_n: 6.065734312267452
    n_contact_samples: 5601
- file: panda-no_crack-0009.csv.gz
  units: adc_counts
  setup: panda
  surface_id: panda-flat
  surface_kind: flat
  scan_start_m:
  - 0.5252909917098426
  - -0.031610252577836666
  - 0.0044
  scan_end_m:
  - 0.5528552616430108
  - -0.019769179017916375
  - 0.0044
  speed_m_s: 0.005
  acquisition_id: panda-no_crack-0009
  label: no_crack
  tile_id: flat
  session: 3
  tile_pose:
    centre_m:
    - 0.5238647984977226
    - -0.03403826331411958
    yaw_rad: -2.761278425365685
  truth:
    kind: flat
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 2.3999999999999995
    normal_force_p98_n: 2.3999999999999995
    n_contact_samples: 5601
- file: rig2020-crack-0000.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-1mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0000
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-1mm
  session: 0
  truth:
    kind: crack
    width_m: 0.001
- file: rig2020-crack-0001.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-1mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0001
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-1mm
  session: 0
  truth:
    kind: crack
    width_m: 0.001
- file: rig2020-crack-0002.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-2mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0749732238486255
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0002
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-2mm
  session: 1
  truth:
    kind: crack
    width_m: 0.002
- file: rig2020-crack-0003.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-2mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0749732238486255
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0003
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-2mm
  session: 1
  truth:
    kind: crack
    width_m: 0.002
- file: rig2020-crack-0004.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-5mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.2606212067118886
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0004
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-5mm
  session: 2
  truth:
    kind: crack
    width_m: 0.005
- file: rig2020-crack-0005.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-5mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.2606212067118886
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0005
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-5mm
  session: 2
  truth:
    kind: crack
    width_m: 0.005
- file: rig2020-crack-0006.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-8mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.44805426633345236
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0006
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-8mm
  session: 3
  truth:
    kind: crack
    width_m: 0.008
- file: rig2020-crack-0007.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-8mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.44805426633345236
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0007
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-8mm
  session: 3
  truth:
    kind: crack
    width_m: 0.008
- file: rig2020-crack-0008.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-10mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.5567654409139593
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0008
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-10mm
  session: 4
  truth:
    kind: crack
    width_m: 0.01
- file: rig2020-crack-0009.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-crack-10mm
  surface_kind: crack
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.5567654409139593
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-crack-0009
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: crack
  tile_id: rig-crack-10mm
  session: 4
  truth:
    kind: crack
    width_m: 0.01
- file: rig2020-no_crack-0000.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-flat
  surface_kind: flat
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0000
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-flat
  session: 0
  truth:
    kind: flat
    width_m: 0.0
- file: rig2020-no_crack-0001.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-flat
  surface_kind: flat
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0001
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-flat
  session: 0
  truth:
    kind: flat
    width_m: 0.0
- file: rig2020-no_crack-0002.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-flat
  surface_kind: flat
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0002
  movement: 2
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-flat
  session: 0
  truth:
    kind: flat
    width_m: 0.0
- file: rig2020-no_crack-0003.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-flat
  surface_kind: flat
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0003
  movement: 3
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-flat
  session: 0
  truth:
    kind: flat
    width_m: 0.0
- file: rig2020-no_crack-0004.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-bump
  surface_kind: bump
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0004
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-bump
  session: 1
  truth:
    kind: bump
    width_m: 0.0
- file: rig2020-no_crack-0005.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-bump
  surface_kind: bump
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0005
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-bump
  session: 1
  truth:
    kind: bump
    width_m: 0.0
- file: rig2020-no_crack-0006.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-bump
  surface_kind: bump
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0006
  movement: 2
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-bump
  session: 1
  truth:
    kind: bump
    width_m: 0.0
- file: rig2020-no_crack-0007.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-bump
  surface_kind: bump
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 11204
  acquisition_id: rig2020-no_crack-0007
  movement: 3
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-bump
  session: 1
  truth:
    kind: bump
    width_m: 0.0
- file: rig2020-no_crack-0008.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-wavy
  surface_kind: wavy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-no_crack-0008
  movement: 0
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-wavy
  session: 2
  truth:
    kind: wavy
    width_m: 0.0
- file: rig2020-no_crack-0009.csv.gz
  units: adc_counts
  setup: rig2020
  surface_id: rig2020-rig-wavy
  surface_kind: wavy
  physics:
    contact_fraction: 1.0
    contact_fraction_all: 1.0
    groove_fraction: 0.0
    normal_force_median_n: 1.96
    normal_force_p98_n: 1.96
    n_contact_samples: 5602
  acquisition_id: rig2020-no_crack-0009
  movement: 1
  pose_frame: tile
  speed_m_s: 0.00457
  label: no_crack
  tile_id: rig-wavy
  session: 2
  truth:
    kind: wavy
    width_m: 0.0
