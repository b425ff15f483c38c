<?xml version="1.0"?>
<opencv_storage>
<image_width>1280</image_width>
<image_height>960</image_height>
<camera_matrix type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt>
<data>320.25 0. 641.5 0. 319.75 478.25 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix"><rows>1</rows><cols>4</cols><dt>d</dt>
<data>0.0213 -0.0057 0.00081 -0.00011</data></distortion_coefficients>
<distortion_model>"fisheye"</distortion_model>
</opencv_storage>
