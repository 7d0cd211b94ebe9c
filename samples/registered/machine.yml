%YAML:1.0
---
# autoseal machine.yml: where the field mat lies on the machine (sealcal teach)
field_to_machine: !!opencv-matrix
   rows: 2
   cols: 3
   dt: d
   data: [ 9.9990252400930424e-01, -1.3962180339145303e-02,
       4.8000000000000028e+01, 1.3962180339145303e-02,
       9.9990252400930424e-01, 352. ]
rotation_deg: 8.0000000000000182e-01
scale: 1.0000000000000002e+00
rms_residual_mm: 4.5669992702039654e-14
max_residual_mm: 5.6843418860808015e-14
points:
   -
      marker: 0
      field_mm: [ -25., 25. ]
      machine_mm: [ 2.2653382391288762e+01, 3.7664850859175397e+02 ]
      residual_mm: 2.4868995751603507e-14
   -
      marker: 1
      field_mm: [ 425., 25. ]
      machine_mm: [ 4.7260951819547569e+02, 3.8293148974436934e+02 ]
      residual_mm: 5.6843418860808015e-14
   -
      marker: 2
      field_mm: [ 425., -325. ]
      machine_mm: [ 4.7749628131417654e+02, 3.2965606341112903e+01 ]
      residual_mm: 5.6843418860808015e-14
   -
      marker: 3
      field_mm: [ -25., -325. ]
      machine_mm: [ 2.7540145509989607e+01, 2.6682625188497525e+01 ]
      residual_mm: 3.5527136788005009e-14
