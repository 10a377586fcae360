$schema: "https://json-schema.org/draft/2020-12/schema"
title: colony run configuration
description: >
  One mission: the building, the robots' cameras, the plan, the renderer and the
  evaluation. Every stage reads its own section. Unknown keys are errors.
type: object
additionalProperties: false
required: [run]

properties:
  run:
    type: string
    pattern: "^[A-Za-z0-9_.-]+$"
    description: Name of the run; outputs go to results/<run>/, renders/<run>/, reports/<run>/.

  sections:
    type: array
    items:
      enum: [world, camera, plan, render, calibrate, sparse, dense, integrate, floorplan,
             measure, view, failures, evaluate, targets]
    uniqueItems: true
    description: >
      Written by the workflow into each stage's config (results/<run>/config/<stage>.yaml):
      the sections that file holds. Leave it out of your own configs (all sections).

  world:
    type: object
    additionalProperties: false
    default: {}
    description: The procedural building (world stage).
    properties:
      seed:
        type: integer
        minimum: 0
        default: 0
        description: Seed of the building generator; the same seed gives byte-identical outputs.
      num_rooms:
        type: integer
        minimum: 1
        maximum: 40
        default: 4
        description: Rooms (along the corridor, alternating sides, north first; in a branched building also along side corridors; in a hall the partitioned areas).
      room_width:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [4.0, 6.0]
        description: Range [min, max] of a room's extent along the corridor, metres.
      room_depth:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [4.0, 6.0]
        description: Range [min, max] of a room's extent away from the corridor, metres.
      corridor_width:
        type: number
        minimum: 1.0
        default: 2.0
        description: Width of the corridor, metres.
      wall_thickness:
        anyOf:
          - {type: number, exclusiveMinimum: 0, maximum: 0.5}
          - {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 0.5}, minItems: 2, maxItems: 2}
        default: 0.15
        description: Thickness of every wall, metres, or a range [min, max] each building draws it from.
      ceiling_height:
        anyOf:
          - {type: number, minimum: 2.2, maximum: 6.0}
          - {type: array, items: {type: number, minimum: 2.2, maximum: 6.0}, minItems: 2, maxItems: 2}
        default: 2.8
        description: Floor-to-ceiling height, metres, or a range [min, max] each building draws it from.
      door_width:
        type: number
        minimum: 0.7
        maximum: 2.0
        default: 1.0
        description: Width of a door opening, metres.
      door_height:
        anyOf:
          - {type: number, minimum: 1.8}
          - {type: array, items: {type: number, minimum: 1.8}, minItems: 2, maxItems: 2}
        default: 2.1
        description: Height of a door opening (a lintel closes the wall above), metres, or a range [min, max] each building draws it from.
      furniture_per_room:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        default: [3, 6]
        description: Range [min, max] of furniture pieces per room (desks, shelves, cabinets, boxes).
      layout:
        enum: [corridor, branched, hall]
        description: "The building's plan: rooms along one corridor, side corridors off a main one, or a hall divided by partitions (absent: corridor)."
      clutter_per_room:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "Range [min, max] of boxes and debris standing anywhere on a room's floor, clear of its door (absent: none, as [0, 0])."
      floor_tilt_std_deg:
        type: number
        minimum: 0
        maximum: 10
        description: "An uneven floor: the ground under each viewpoint tilts the robot about its contact point by a smooth seeded slope field with this std per axis, degrees; the priors do not know it (absent: flat)."
      posters_per_room:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        default: [3, 6]
        description: Range [min, max] of posters and pictures hung in each room.
      texture_size:
        type: integer
        minimum: 64
        maximum: 4096
        default: 1024
        description: Side of each square procedural texture, pixels.
      texture_extent:
        type: number
        exclusiveMinimum: 0
        default: 2.5
        description: Metres of surface one texture tile covers (texture_size px map to this).
      light_radiance:
        type: number
        exclusiveMinimum: 0
        default: 12.0
        description: Radiance of the ceiling area lights (linear RGB units).
      lights_per_room:
        type: integer
        minimum: 1
        maximum: 8
        default: 2
        description: Ceiling area lights per room (the corridor gets one per 4 m).
      occupancy_resolution:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.05
        description: Cell size of the occupancy grid, metres.
      robot_radius:
        type: number
        minimum: 0
        default: 0.2
        description: Robot radius by which obstacles are inflated in the occupancy grid, metres.

  camera:
    type: object
    additionalProperties: false
    default: {}
    description: The single camera every robot carries.
    properties:
      width:
        type: integer
        minimum: 16
        default: 640
        description: Image width, pixels.
      height:
        type: integer
        minimum: 16
        default: 480
        description: Image height, pixels.
      hfov_deg:
        type: number
        exclusiveMinimum: 10
        exclusiveMaximum: 170
        default: 60.0
        description: Horizontal field of view, degrees.
      mount_height:
        type: number
        exclusiveMinimum: 0
        default: 0.4
        description: Height of the camera's optical centre above the floor, metres.
      mount_pitch_deg:
        type: number
        minimum: -45
        maximum: 45
        default: 5.0
        description: Camera pitch, degrees; positive looks up.
      mount_error:
        type: object
        additionalProperties: false
        description: "Each robot's camera mounted off the nominal height, pitch and roll by a seeded draw (plan.seed), fixed for the mission; the estimators know only the nominal mount (absent: exact)."
        properties:
          height_std_m: {type: number, minimum: 0, default: 0.0, description: Height error's standard deviation, metres.}
          pitch_std_deg: {type: number, minimum: 0, default: 0.0, description: Pitch error's standard deviation, degrees.}
          roll_std_deg: {type: number, minimum: 0, default: 0.0, description: Roll about the optical axis, standard deviation, degrees.}

  plan:
    type: object
    additionalProperties: false
    default: {}
    description: Where the robots observe from (plan stage).
    properties:
      mode:
        type: string
        enum: [manual, auction]
        default: manual
        description: "manual: stations are listed below; auction: stations are generated and the market assigns them."
      robots:
        type: array
        default: []
        description: "Auction mode: the team, each robot with its start pose; robots without x and y start side by side at the building's entrance (world.json's entrance.starts, in order)."
        items:
          type: object
          additionalProperties: false
          required: [id]
          dependentRequired: {x: [y], y: [x]}
          properties:
            id: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: Robot id.}
            x: {type: number, description: Start x, metres (with y; without both, a place at the entrance).}
            y: {type: number, description: Start y, metres.}
            yaw_deg: {type: number, default: 0.0, description: Start heading, degrees.}
      generate_stations:
        type: boolean
        default: true
        description: "Auction mode: generate stereo stations covering the walls."
      baseline:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Distance between a station's two viewpoints, metres.
      coverage:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.9
        description: Share of the GT wall length the generated stations must see from both viewpoints.
      max_stations:
        type: integer
        minimum: 1
        default: 30
        description: Upper limit on generated stations.
      candidate_spacing:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: Spacing of the lattice of candidate station midpoints, metres.
      headings:
        type: integer
        minimum: 1
        default: 8
        description: Viewing directions tried at each candidate midpoint.
      range:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [1.5, 8.0]
        description: "[min, max] distance at which a station counts a wall as seen, metres."
      cities:
        type: integer
        minimum: 0
        default: 0
        description: "Auction mode: single-robot observation points known at the start (paper §5)."
      hidden_rooms:
        type: array
        items: {type: string}
        default: []
        description: Rooms whose observation points appear when a robot reaches their door; each gets a known point there.
      hidden_cities:
        type: integer
        minimum: 0
        default: 0
        description: Observation points hidden in hidden_rooms (spread over them), revealed at their doorways.
      speed:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: Robot speed for the schedule, m/s.
      dwell:
        type: number
        minimum: 0
        default: 5.0
        description: Time a robot spends at a task (capturing), seconds.
      objective:
        type: string
        enum: [distance, makespan, weighted]
        default: distance
        description: "Auction mode: what the market minimises. distance: the team's total path length (the paper's); makespan: the longest robot's travel and dwell time, equal ones going to the shorter total; weighted: (1 - makespan_weight) x total length + makespan_weight x longest work, time counted as metres at plan.speed."
      makespan_weight:
        type: number
        minimum: 0
        maximum: 1
        default: 0.5
        description: "objective weighted: weight of the longest robot's work against the total distance."
      knowledge:
        type: string
        enum: [oracle, outline, none]
        default: oracle
        description: "Auction mode: what the planner knows of the building. oracle: the GT walls and occupancy, furniture included; outline: the operator's approximate floor plan (spaces, doors and walls, no furniture, each wall line off by a seeded error of plan.outline_error_m), the robots mapping what they run into as they go; none: only the building within 1 m of each robot's start, the stations looking across the frontier of what is mapped (explore in rounds to go further)."
      outline_error_m:
        type: number
        minimum: 0
        default: 0.1
        description: "knowledge outline: standard deviation of each wall line's position error across it, metres."
      explore:
        type: object
        additionalProperties: false
        default: {}
        description: "Exploration in rounds (auction mode): after each round's capture the map is integrated, the walls it has not seen are planned as new stations from where the robots stand, and auctioned."
        properties:
          rounds: {type: integer, minimum: 1, default: 1, description: "Most capture rounds; 1: the mission's own stations alone, no exploration."}
          min_gain: {type: number, minimum: 0, maximum: 1, default: 0.02, description: "Stop once a round adds less than this share of the walls' length to what the map has seen, or before a round whose stations the planner expects to add less (knowledge none: once a round's map finds less than this share of the free floor known after it as new floor)."}
          budget_m:
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
            description: "Stop once the team has driven this far, metres (null: no budget)."
      deals:
        type: array
        items: {type: string, enum: [single, swap, bundle]}
        default: [single, swap, bundle]
        description: Deal kinds the robots may trade; empty = the executive's greedy awards alone.
      odometry:
        type: object
        additionalProperties: false
        default: {}
        description: "Auction mode: dead-reckoning noise that makes the pose priors."
        properties:
          trans_std: {type: number, minimum: 0, default: 0.01, description: Distance error, m per sqrt(m) travelled.}
          yaw_std_per_m_deg: {type: number, minimum: 0, default: 0.1, description: Heading drift, deg per sqrt(m) travelled.}
          yaw_std_per_rad_deg: {type: number, minimum: 0, default: 0.2, description: Heading error, deg per sqrt(rad) turned.}
      seed:
        type: integer
        minimum: 0
        default: 0
        description: Seed of the prior-pose noise.
      prior_xy_std:
        type: number
        minimum: 0
        default: 0.05
        description: Standard deviation of each robot's belief of its x and y, metres (manual mode).
      prior_yaw_std_deg:
        type: number
        minimum: 0
        default: 1.0
        description: Standard deviation of each robot's belief of its heading, degrees (manual mode).
      bound_sigma:
        type: number
        exclusiveMinimum: 0
        default: 3.0
        description: Prior bounds dtheta_max and dT_max, in standard deviations of the relative prior error.
      stations:
        type: array
        default: []
        description: "Manual mode: each station is two robots' viewpoints that form a stereo pair."
        items:
          type: object
          additionalProperties: false
          required: [id, left, right]
          properties:
            id:
              type: string
              pattern: "^[A-Za-z0-9_-]+$"
              description: Station id, used in paths.
            left: {$ref: "#/$defs/viewpoint"}
            right: {$ref: "#/$defs/viewpoint"}

  render:
    type: object
    additionalProperties: false
    default: {}
    description: The Mitsuba renderer (render stage).
    properties:
      variant:
        type: string
        enum: [auto, llvm_ad_rgb, scalar_rgb]
        default: auto
        description: "Mitsuba variant; auto takes llvm_ad_rgb when a usable libLLVM is found, else scalar_rgb."
      spp:
        type: integer
        minimum: 1
        default: 64
        description: Samples per pixel of the RGB path tracer (ldsampler rounds up to a power of 4).
      denoiser:
        type: string
        enum: [none, oidn]
        description: "none (absent): the path tracer's image as it is; oidn: Intel Open Image Denoise (CPU), guided by albedo and normal images of the same samples per pixel, so fewer samples give a cleaner image."
      sampler:
        type: string
        enum: [ldsampler, independent, multijitter, stratified]
        default: ldsampler
        description: Mitsuba sample generator of the RGB pass; the low-discrepancy one has the least noise per sample.
      max_depth:
        type: integer
        minimum: 2
        default: 4
        description: Longest light path of the path tracer (2 = direct light only, 4 = two indirect bounces).
      exposure:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Linear scale applied to radiance before the sRGB curve.
      seed:
        type: integer
        minimum: 0
        default: 0
        description: Seed of the render noise; the same seed gives the same pixels, another seed another draw.
      near_clip:
        type: number
        exclusiveMinimum: 0
        default: 0.01
        description: Near-clip distance of the sensor, metres.

  calibrate:
    type: object
    additionalProperties: false
    default: {}
    description: Cooperative calibration of each station's pair (calibrate stage, paper section 4.1).
    properties:
      descriptor:
        type: string
        enum: [invariants, sift]
        default: invariants
        description: "Features: multi-scale Harris points with Schmid-Mohr grey-value invariants (the paper's), or OpenCV SIFT."
      fallback:
        type: [string, "null"]
        enum: [invariants, sift, null]
        default: sift
        description: "Descriptor tried, with the same gating and checks, on a pair that descriptor fails (null: none)."
      num_features:
        type: integer
        minimum: 8
        default: 2000
        description: Interest points kept per image.
      ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.8
        description: Lowe's ratio test, nearest over second-nearest descriptor distance.
      gated:
        type: boolean
        default: true
        description: Restrict candidates to the pose-prior gating region (section 4.1.2).
      threshold_px:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Inlier threshold of the robust essential-matrix estimate, pixels.
      min_inliers:
        type: integer
        minimum: 8
        default: 30
        description: A pair with fewer inliers fails.
      bound_slack:
        type: number
        minimum: 1
        default: 1.5
        description: A pair whose estimate lies beyond this multiple of the prior bounds fails.
      min_floor_score:
        type: number
        minimum: -1
        maximum: 1
        default: 0.3
        description: Least mean ZNCC of the floor-plane sweep for the floor to give the metric scale; else the prior baseline.
      dense_refine:
        type: boolean
        default: true
        description: "Refine heading and baseline direction by the vertical offsets of dense matches (refine_stereo's matcher)."
      dense_refine_iterations:
        type: integer
        minimum: 1
        default: 2
        description: Most rounds of rectify, match and refit in the dense refinement; it stops once the pose settles.
      require_refined_pose:
        type: boolean
        default: true
        description: "Fail a pair whose dense refinement ran but could not confirm the pose (it keeps the feature pose), then try calibrate.fallback; dense makes no depth of a failed pair."
      refine_stereo:
        type: object
        additionalProperties: false
        default: {}
        description: "The dense refinement's matcher: the dense section's matching and rectification keys, with the dense section's schema defaults but block_size 5 (dense's before it went to 7). Its own, not the mission's dense section, so a dense setting (a stereo study) does not calibrate again."
        properties:
          block_size: {$ref: "#/properties/dense/properties/block_size", default: 5}  # the dense default before the stereo study set 7: the calibrations stay as they were
          p1: {$ref: "#/properties/dense/properties/p1"}
          p2: {$ref: "#/properties/dense/properties/p2"}
          mode: {$ref: "#/properties/dense/properties/mode"}
          uniqueness_ratio: {$ref: "#/properties/dense/properties/uniqueness_ratio"}
          speckle_window: {$ref: "#/properties/dense/properties/speckle_window"}
          speckle_range: {$ref: "#/properties/dense/properties/speckle_range"}
          lr_max_diff: {$ref: "#/properties/dense/properties/lr_max_diff"}
          edge_jump_px: {$ref: "#/properties/dense/properties/edge_jump_px"}
          min_zncc: {$ref: "#/properties/dense/properties/min_zncc"}
          hole_rim_px: {$ref: "#/properties/dense/properties/hole_rim_px"}
          hole_min_area: {$ref: "#/properties/dense/properties/hole_min_area"}
          wls: {$ref: "#/properties/dense/properties/wls"}
          wls_lambda: {$ref: "#/properties/dense/properties/wls_lambda"}
          wls_sigma: {$ref: "#/properties/dense/properties/wls_sigma"}
          disparity_margin: {$ref: "#/properties/dense/properties/disparity_margin"}
          max_num_disparities: {$ref: "#/properties/dense/properties/max_num_disparities"}
          max_epipole_margin: {$ref: "#/properties/dense/properties/max_epipole_margin"}
          max_rectify_rotation_deg: {$ref: "#/properties/dense/properties/max_rectify_rotation_deg"}
          rectify_alpha: {$ref: "#/properties/dense/properties/rectify_alpha"}
          interpolation: {$ref: "#/properties/dense/properties/interpolation"}

  sparse:
    type: object
    additionalProperties: false
    default: {}
    description: Triangulation of each calibrated pair's inliers (sparse stage).
    properties:
      max_reprojection_px:
        type: number
        exclusiveMinimum: 0
        default: 1.5
        description: Points whose reprojection error exceeds this in either view are rejected, pixels.
      min_angle_deg:
        type: number
        minimum: 0
        default: 1.0
        description: Points seen under a smaller triangulation angle are rejected, degrees.
      disparity_sigma_px:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: Matching noise assumed for the depth uncertainty sigma_Z = Z^2 sigma_d / (B f), pixels.

  dense:
    type: object
    additionalProperties: false
    default: {}
    description: Dense stereo of each calibrated pair (dense stage, paper section 4.3).
    properties:
      block_size:
        type: integer
        minimum: 1
        maximum: 31
        default: 7
        description: SGBM matching block side, pixels (odd). 7 since 2026-12-25, from the stereo study (docs/config.md).
      p1:
        type: integer
        minimum: 0
        default: 0
        description: SGBM penalty for disparity changes of 1 between neighbours; 0 = 8 * channels * block_size^2.
      p2:
        type: integer
        minimum: 0
        default: 0
        description: SGBM penalty for larger disparity changes; 0 = 32 * channels * block_size^2.
      mode:
        type: string
        enum: [sgbm, hh, sgbm_3way, hh4]
        default: hh
        description: "OpenCV StereoSGBM mode: 5 directions (sgbm), 8 directions (hh), the faster 3-way or 4-path variants."
      uniqueness_ratio:
        type: integer
        minimum: 0
        maximum: 100
        default: 15
        description: Margin (percent) by which the best matching cost must beat the second best.
      speckle_window:
        type: integer
        minimum: 0
        default: 600
        description: Largest connected blob of disparities (pixels) removed as a speckle; 0 turns speckle filtering off.
      speckle_range:
        type: integer
        minimum: 0
        default: 2
        description: Disparity variation within a blob that still counts as one speckle, pixels.
      lr_max_diff:
        type: [number, "null"]
        minimum: 0
        default: 1.0
        description: "Left-right consistency check (a second match, right to left), largest disagreement kept, pixels; null: no check."
      edge_jump_px:
        type: number
        minimum: 0
        default: 2.0
        description: Disparity step (px) that marks a depth edge; pixels within half a block of one are dropped. 0 keeps them.
      min_zncc:
        type: number
        minimum: -1
        maximum: 1
        default: -1
        description: "Least 9x9 ZNCC of the left image and the right warped by the window's mean disparity; -1 turns it off."
      hole_rim_px:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        default: [2, 1]
        description: Drop matches within [along, across the rows] pixels of a hole of hole_min_area or more; [0, 0] keeps them.
      hole_min_area:
        type: integer
        minimum: 1
        default: 100
        description: Holes smaller than this (pixels; isolated rejections inside a surface) keep their rim.
      stretch:
        type: array
        items: {type: number, exclusiveMinimum: 0.2, maximum: 5}
        default: [1.2, 1.45]
        description: Right-image row stretches k of extra SGBM passes (k fits a disparity slope of 1 - k px/px); [] is off.
      wide_block_size:
        type: integer
        minimum: 0
        default: 0
        description: Block side of one more SGBM pass that fills what the earlier passes left empty, pixels; 0 turns it off.
      fill:
        type: string
        enum: [none, background]
        default: none
        description: "Rejected pixels: none keeps them invalid; background fills them from the surface behind (occlusion fill)."
      wls:
        type: boolean
        default: false
        description: Smooth the disparity with opencv-contrib's edge-aware WLS filter (ximgproc) after the checks.
      wls_lambda:
        type: number
        exclusiveMinimum: 0
        default: 8000.0
        description: WLS smoothness weight.
      wls_sigma:
        type: number
        exclusiveMinimum: 0
        default: 1.5
        description: WLS colour sensitivity.
      disparity_margin:
        type: number
        minimum: 0
        default: 0.2
        description: "Share of the sparse points' disparity range added on both sides of the search range (at least 16 px; never past 2 px short of infinity)."
      max_num_disparities:
        type: integer
        minimum: 16
        default: 800
        description: A search range wider than this fails the pair.
      max_epipole_margin:
        type: number
        minimum: 0
        default: 0.5
        description: Rectification fails when the epipole lies inside the image widened by this share of its size on every side.
      floor_plane:
        type: boolean
        default: true
        description: "Give the known floor plane's depth to the pixels that pass the floor test (floor_min_zncc)."
      floor_min_zncc:
        type: number
        minimum: -1
        maximum: 1
        default: 0.6
        description: Least 11x11 ZNCC of the left image and the floor-warped right for a pixel to pass the floor test.
      plane_sweep:
        type: boolean
        default: true
        description: "Sweep planes of the scene's wall and ceiling directions over the pixels SGBM and the floor test left empty (plane_min_zncc)."
      plane_min_zncc:
        type: number
        minimum: -1
        maximum: 1
        default: 0.7
        description: Least 11x11 ZNCC of the left image and the plane-warped right for a pixel to take a swept plane's depth.
      max_rectify_rotation_deg:
        type: number
        exclusiveMinimum: 0
        default: 40.0
        description: Rectification fails when it turns either camera by more than this.
      rectify_alpha:
        anyOf:
          - {const: auto}
          - {type: number, minimum: 0, maximum: 1}
        default: auto
        description: "OpenCV's free scaling of the rectified images (0: only valid pixels, 1: every source pixel kept); auto: of 0, 0.25, ..., 1 the one keeping the most of the left image at full resolution."
      interpolation:
        enum: [nearest, linear, cubic, lanczos4]
        default: linear
        description: "How the rectified images are resampled from the renders (OpenCV remap: INTER_NEAREST, INTER_LINEAR, INTER_CUBIC, INTER_LANCZOS4)."

  integrate:
    type: object
    additionalProperties: false
    default: {}
    description: "Map integration (integrate stage): a GTSAM pose graph over every calibrated viewpoint, and the fused map."
    properties:
      robust:
        type: string
        enum: [gnc, huber, none]
        default: gnc
        description: "How pair and map-to-map factors are made robust: gnc (GTSAM's graduated non-convexity), huber, none."
      huber_k:
        type: number
        exclusiveMinimum: 0
        default: 1.345
        description: Huber threshold in standard deviations (robust = huber).
      gnc_inlier_probability:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.99
        description: "GNC: a factor whose whitened error exceeds the chi-square quantile at this probability is an outlier."
      pair_rot_sigma_deg:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Rotation std of a calibrated pair's relative pose at 200 inliers, deg; it grows as 1/sqrt(inliers).
      pair_trans_sigma_m:
        type: number
        exclusiveMinimum: 0
        default: 0.01
        description: Translation std of a calibrated pair's relative pose at 200 inliers, m; it grows as 1/sqrt(inliers).
      visual:
        type: boolean
        default: true
        description: "Add map-to-map factors by locating each station's triangulated SIFT points in another's left image (PnP)."
      visual_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.8
        description: Lowe ratio of the SIFT matches (left-right within a station, and map to image).
      visual_threshold_px:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: PnP RANSAC reprojection threshold, px.
      visual_min_inliers:
        type: integer
        minimum: 6
        default: 30
        description: A PnP result is kept with at least this many inliers (as calibrate.min_inliers for a pair).
      visual_min_visible:
        type: number
        minimum: 0
        maximum: 1
        default: 0.2
        description: "Two stations are tried when this share of one's SIFT map projects into the other's left image."
      visual_gate_px:
        anyOf: [{type: number, exclusiveMinimum: 0}, {type: "null"}]
        default: 40.0
        description: "A map point matches only the other image's keypoints within this of where the poses optimised without map-to-map factors project it, px; null: any keypoint (a ratio test over the whole image)."
      visual_max_correction_m:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: A PnP result further than this from the poses optimised without map-to-map factors is refused, m.
      visual_max_correction_deg:
        type: number
        exclusiveMinimum: 0
        default: 5.0
        description: The same bound on rotation, deg.
      icp:
        type: boolean
        default: true
        description: Add map-to-map factors from ICP between stations whose dense clouds overlap.
      icp_voxel_m:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Voxel size the pair clouds are downsampled to for ICP, m.
      icp_max_distance_m:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: Largest correspondence distance of the first ICP round, m; later rounds halve it twice.
      icp_min_overlap:
        type: number
        minimum: 0
        maximum: 1
        default: 0.2
        description: Share of either cloud within half icp_max_distance_m of the other (current poses) for ICP to be tried.
      icp_min_fitness:
        type: number
        minimum: 0
        maximum: 1
        default: 0.3
        description: Least share of the source with a correspondence in the last ICP round for a result to be kept.
      icp_max_rmse_m:
        type: number
        exclusiveMinimum: 0
        default: 0.03
        description: Largest inlier RMSE of the last ICP round for a result to be kept, m.
      icp_effective_points:
        type: number
        exclusiveMinimum: 0
        default: 200
        description: "Independent constraints an ICP result is worth: its information matrix is scaled to this many points."
      fuse_voxel_m:
        type: number
        exclusiveMinimum: 0
        default: 0.02
        description: Voxel size of the fused global map, m.

  floorplan:
    type: object
    additionalProperties: false
    default: {}
    description: "Floor plan (floorplan stage): walls, doors and rooms from horizontal slices of the global map."
    properties:
      band_m:
        anyOf:
          - {const: auto}
          - {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: auto
        description: "Height band the walls are cut from, m above the floor: above door tops and furniture, below the ceiling; auto: from the map's heights (pipeline.floorplan.heights)."
      door_band_m:
        anyOf:
          - {const: auto}
          - {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: auto
        description: "Height band (m) looked through for doors, below the door tops; auto: from the map's heights."
      door_behind_m:
        type: number
        exclusiveMinimum: 0
        default: 0.3
        description: A face is open where map points lie at least this far behind it (seen through a door), m.
      resolution_m:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: Cell size of the occupancy raster and the room raster, m.
      min_points:
        type: integer
        minimum: 1
        default: 40
        description: Band points a wall face needs.
      max_gap_m:
        type: number
        exclusiveMinimum: 0
        default: 0.3
        description: Gap along a wall line that splits a face, m; collinear pieces closer than this are one face.
      min_wall_length_m:
        type: number
        exclusiveMinimum: 0
        default: 0.4
        description: Shorter wall pieces are dropped.
      min_room_area_m2:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: Smaller enclosed regions are not rooms.
      close_unseen_gaps:
        type: boolean
        default: true
        description: "For the rooms, close what no camera looked at: the stretches of gaps between collinear wall faces that the map shows nothing behind or the wall's other face behind, the unseen ends of spaces the cameras stood in, and unseen room corners; false: only doors close."
      obstacle_band_m:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        default: [0.05, 1.0]
        description: "Traversability grid (traversable.npz): map points between these heights over the floor, m, are obstacles; up to above a desk's top, so routes keep out from under desks."
      floor_tolerance_m:
        type: number
        exclusiveMinimum: 0
        default: 0.03
        description: "Traversability grid: map points at most this far from the floor plane (above or below) are floor, and their cells free unless an obstacle is within the robot's radius (robot_radius_m), m."
      obstacle_min_points:
        type: integer
        minimum: 1
        default: 2
        description: "Traversability grid: band points a cell needs to be an obstacle."
      robot_radius_m:
        type: number
        minimum: 0
        default: 0.2
        description: "Traversability grid: the robot's radius its obstacles grow by, m; must equal world.robot_radius (the GT grid's), which this stage does not read."

  measure:
    type: object
    additionalProperties: false
    default: {}
    description: "Measurements (measure stage, colony measure): distances in a view's depth map with their uncertainty, and the objects standing in the map (pipeline.measure)."
    properties:
      disparity_sigma_px:
        type: number
        exclusiveMinimum: 0
        default: 0.25
        description: "The dense matching's disparity noise, px: a depth's std is Z^2 sigma_d / (B f)."
      object_min_height_m:
        type: number
        minimum: 0
        default: 0.04
        description: Map points lower than this over the floor are floor, not objects, m.
      object_max_height_m:
        anyOf:
          - {const: auto}
          - {type: number, exclusiveMinimum: 0}
        default: auto
        description: "Objects are cut from map points below this height, m; auto: 0.3 m under the ceiling the floor plan read from the map."
      object_wall_clearance_m:
        type: number
        minimum: 0
        default: 0.05
        description: Map points this close to a wall face of the floor plan are wall, m.
      object_resolution_m:
        type: number
        exclusiveMinimum: 0
        default: 0.02
        description: Cell of the top-view raster objects are cut from, m.
      object_close_m:
        type: number
        minimum: 0
        default: 0.18
        description: Gaps up to this wide between an object's points are closed (its faces seen apart), m.
      object_min_points:
        type: integer
        minimum: 1
        default: 300
        description: Map points an object needs.

  view:
    type: object
    additionalProperties: false
    default: {}
    description: "Views of the map from where no robot stood (view stage, colony view; pipeline.view), scored against the GT scene rendered there."
    properties:
      viewpoints:
        anyOf:
          - {const: auto}
          - type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [x, y, z, yaw_deg, pitch_deg]
              properties:
                id: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
                x: {type: number}
                y: {type: number}
                z: {type: number, exclusiveMinimum: 0}
                yaw_deg: {type: number}
                pitch_deg: {type: number, minimum: -89, maximum: 89}
        default: auto
        description: "The viewpoints (world metres, degrees; z the camera's height), or auto: view.count of them drawn in the spaces of world.json (the building map the planner reads) that hold a station."
      count:
        type: integer
        minimum: 1
        default: 6
        description: "auto: how many viewpoints."
      seed:
        type: integer
        default: 0
        description: "auto: the viewpoints' seed."
      heights_m:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        default: [0.4, 1.6]
        description: "auto: the cameras' heights, in turn (a robot's, a person's eye)."
      pitches_deg:
        type: array
        items: {type: number, minimum: -89, maximum: 89}
        minItems: 1
        default: [5.0, -10.0]
        description: "auto: the pitch at each of heights_m (positive looks up)."
      wall_clearance_m:
        type: number
        minimum: 0
        default: 0.5
        description: "auto: a viewpoint stands at least this far from every wall face, m."

  failures:
    type: object
    additionalProperties: false
    default: {}
    description: "The colony's casualties: robots that die during the mission and robots whose cameras degrade."
    properties:
      robots:
        type: array
        default: []
        description: Robots that fail during the mission.
        items:
          type: object
          additionalProperties: false
          required: [robot, time]
          properties:
            robot: {type: string, description: Robot id.}
            time: {type: number, minimum: 0, description: Mission time of the failure, seconds.}
      cameras:
        type: array
        default: []
        description: Robots whose camera is degraded.
        items:
          type: object
          additionalProperties: false
          required: [robot]
          properties:
            robot: {type: string, description: Robot id.}
            noise_std: {type: number, minimum: 0, default: 0.0, description: "Extra Gaussian sensor noise, grey levels (0-255), independent per pixel and channel."}
            blur_sigma_px: {type: number, minimum: 0, default: 0.0, description: Defocus blur (Gaussian), pixels.}
            dead_pixels: {type: number, minimum: 0, maximum: 1, default: 0.0, description: Share of pixels stuck at black or white (the same pixels in every image of that camera).}
            exposure_drift: {type: number, default: 0.0, description: "Exposure change in stops per minute of mission time: the image at time t (s) is scaled by 2^(drift t / 60)."}

  evaluate:
    type: object
    additionalProperties: false
    default: {}
    description: Scoring against ground truth (evaluate stage).
    properties:
      max_backprojected_points:
        type: integer
        minimum: 100
        default: 200000
        description: Cap on GT-depth pixels lifted per image for the mesh self-check (random, seeded).
      mesh_tolerance:
        type: number
        exclusiveMinimum: 0
        default: 0.01
        description: Distance to the GT mesh below which a back-projected depth pixel counts as consistent, metres.
      calibration_methods:
        type: array
        items: {type: string, enum: [ungated, five_point, opencv_sift, pycolmap_sift]}
        uniqueItems: true
        default: [ungated, five_point, opencv_sift, pycolmap_sift]
        description: "Methods run beside the configured one: ungated (no gating), five_point (no mount), OpenCV and pycolmap SIFT."

  targets:
    type: object
    additionalProperties: false
    default: {}
    description: "The scorecard's targets: evaluate's summary marks each met or missed, and the report shows them."
    properties:
      render_within_tolerance_min: {type: number, minimum: 0, maximum: 1, default: 0.99, description: "GT depth self-check: least share of an image's pixels within evaluate.mesh_tolerance of the mesh."}
      plan_all_tasks_done: {type: boolean, default: true, description: Every task that appeared is done.}
      calibrate_calibrated_share: {type: number, minimum: 0, maximum: 1, default: 0.9, description: Least share of the stations calibrated.}
      calibrate_rotation_deg: {type: number, exclusiveMinimum: 0, default: 0.05, description: Largest median rotation error, degrees.}
      calibrate_direction_deg: {type: number, exclusiveMinimum: 0, default: 0.5, description: Largest median translation direction error, degrees.}
      calibrate_scale_pct: {type: number, exclusiveMinimum: 0, default: 2.0, description: Largest median scale error, percent.}
      dense_completeness: {type: number, minimum: 0, maximum: 1, default: 0.85, description: Least completeness on stereo surfaces (pooled over the pairs with depth).}
      dense_rms_over_theory_max: {type: number, exclusiveMinimum: 0, default: 2.0, description: "Largest trimmed RMS / theory of a judged 1-m depth bin."}
      dense_rms_over_theory_median: {type: number, exclusiveMinimum: 0, default: 1.2, description: "Largest median over the judged bins of the trimmed RMS / theory."}
      integrate_ate_ratio: {type: number, exclusiveMinimum: 0, default: 0.2, description: Largest ATE of the optimised poses over the odometry's.}
      integrate_map_f1: {type: number, minimum: 0, maximum: 1, default: 0.8, description: Least global map F1 at 10 cm.}
      floorplan_wall_f1: {type: number, minimum: 0, maximum: 1, default: 0.85, description: Least wall-face F1 at 10 cm.}
      floorplan_rooms_found: {anyOf: [{type: number, minimum: 0, maximum: 1}, {type: "null"}], default: 1.0, description: "Least share of the GT rooms (the corridors joined into one) found: an estimated room overlaps it by IoU 0.5 or more. null: not judged."}
      floorplan_room_iou: {anyOf: [{type: number, minimum: 0, maximum: 1}, {type: "null"}], default: 0.85, description: "Least mean IoU over the GT rooms (a room not found counts 0). null: not judged."}
      measure_found_share: {anyOf: [{type: number, minimum: 0, maximum: 1}, {type: "null"}], default: 0.8, description: "Least share of the GT furniture found: an object's footprint overlaps it by IoU 0.5 or more. null: not judged."}
      measure_size_error_m: {anyOf: [{type: number, exclusiveMinimum: 0}, {type: "null"}], default: 0.03, description: "Largest median size error (width, depth, height) of the furniture found, m. null: not judged."}
      view_covered_share: {anyOf: [{type: number, minimum: 0, maximum: 1}, {type: "null"}], default: 0.9, description: "Least median share of the pixels the map covers, over the views from viewpoints inside a space of the building. null: not judged."}
      view_psnr_db: {anyOf: [{type: number}, {type: "null"}], default: 25.0, description: "Least median PSNR of the views on the pixels they cover, dB. null: not judged."}
      view_ssim: {anyOf: [{type: number, maximum: 1}, {type: "null"}], default: 0.8, description: "Least median SSIM of the views on the pixels they cover. null: not judged."}
      view_depth_error_m: {anyOf: [{type: number, exclusiveMinimum: 0}, {type: "null"}], default: 0.02, description: "Largest median depth error of the views on the pixels they cover, m. null: not judged."}
      runtime_min: {type: number, exclusiveMinimum: 0, default: 10.0, description: "Longest mission runtime, minutes (first job's start to last job's end)."}

$defs:
  viewpoint:
    type: object
    additionalProperties: false
    required: [robot, x, y, yaw_deg]
    properties:
      robot:
        type: string
        pattern: "^[A-Za-z0-9_-]+$"
        description: Robot id.
      x: {type: number, description: World x of the robot, metres.}
      y: {type: number, description: World y of the robot, metres.}
      yaw_deg: {type: number, description: Heading, degrees counter-clockwise from +x.}
