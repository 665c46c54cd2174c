own:
  length: 4.0
  beam: 1.5
note: hull sizes [m] of the vessels of each case (the scenario schema has discs)
imazu_01:
- name: TS1
  length: 10.0
  beam: 3.0
imazu_02:
- name: TS1
  length: 10.0
  beam: 3.0
imazu_03:
- name: TS1
  length: 10.0
  beam: 3.0
imazu_04:
- name: TS1
  length: 10.0
  beam: 3.0
imazu_05:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_06:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_07:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_08:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_09:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_10:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_11:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
imazu_12:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_13:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_14:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_15:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_16:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_17:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_18:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_19:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_20:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_21:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
imazu_22:
- name: TS1
  length: 10.0
  beam: 3.0
- name: TS2
  length: 10.0
  beam: 3.0
- name: TS3
  length: 10.0
  beam: 3.0
