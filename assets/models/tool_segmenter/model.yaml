# sdslam tool segmenter
command: "scripts/train_tool_segmenter.py --sdslam /work/s29/bin_main --cache /work/s29/segcache192 --own-texture-seeds 3 --out /work/s29/model_own3"
input_width: 192
input_height: 144
input: "RGB in [0, 1], 1 x 3 x H x W"
output: "tool logits, 1 x 1 x H x W"
architecture: "U-Net, 3 levels, 8-16-32 channels"
parameters: 53361
training_frames: 1340
tool_free_frames: 602
random_textures: 40
photo_textures: 24
textures_used: 54
epochs: 25
seed: 1
held_out_iou: 0.8960
held_out_iou_per_sequence:
  - {scene: heart, tool_size: 1.8, textured: true, texture: procedural, iou: 0.9471}
  - {scene: organ, tool_size: 1.2, textured: false, texture: procedural, iou: 0.9368}
  - {scene: mandala, tool_size: 0.6, textured: true, texture: procedural, iou: 0.7268}
  - {scene: heart, tool_size: 1.5, textured: true, texture: grace_hopper.jpg, iou: 0.9167}
  - {scene: organ, tool_size: 1.0, textured: false, texture: coffee.png, iou: 0.7318}
seconds: 705
refine_radius: 10
refine_eps: 1e-05
refine_guide: colour
threshold: 0.60
threshold_command: "scripts/train_tool_segmenter.py --calibrate-only --refine-radius 10 --out assets/models/tool_segmenter"
threshold_validation_iou: 0.8724
threshold_validation_iou_at_0_5: 0.8640
