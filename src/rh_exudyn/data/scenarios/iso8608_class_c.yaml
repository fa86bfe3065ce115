# General roughness: ISO 8608 class C random road, independent tracks.
schema: rh-exudyn/scenario
version: 1
name: iso8608_class_c
description: ISO 8608 class C random road at 80 km/h, independent tracks
speed: 80 km/h
duration: 10 s
time_step: 1 ms
seed: 8608
enveloping: tandem
road:
  type: iso8608
  road_class: C
  length: 240 m
  correlated: false
