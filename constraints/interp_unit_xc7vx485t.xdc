# interp_unit on a Virtex-7 (XC7VX485T) -- Vivado XDC.
# Matches the top level emitted by `python -m gen.verilog` (module interp_unit, SPEC section 4)
# for the default configuration: --width 1024 --height 768 --step 5 --eps-port --fill linear.
# `eps` exists only with --eps-port: delete its lines for a fixed tolerance.
# (tests/test_constraints.py checks that every port named here exists in the generated Verilog.)

# ---- timing: 90 MHz, SaarCOR's clock (the unit's target); tighten for a faster host ----------
create_clock -name clk -period 11.111 [get_ports clk]

# ---- pins: PLACEHOLDERS ---------------------------------------------------------------------
# The unit is meant as a core inside a host design (synthesised without I/O pads), so it has no
# pins of its own. For a stand-alone test build, replace every <PLACEHOLDER_...> with a package
# pin of your board and remove the leading "#PIN ". Nothing below is a real pin assignment.

#PIN set_property PACKAGE_PIN <PLACEHOLDER_CLK> [get_ports clk]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_RST> [get_ports rst]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_START> [get_ports start]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_BUSY> [get_ports busy]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_DONE> [get_ports done]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_EPS> [get_ports {eps[*]}]  ;# 9 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_RAY_TVALID> [get_ports m_ray_tvalid]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_RAY_TREADY> [get_ports m_ray_tready]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_RAY_TDATA> [get_ports {m_ray_tdata[*]}]  ;# 24 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_S_PIX_TVALID> [get_ports s_pix_tvalid]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_S_PIX_TREADY> [get_ports s_pix_tready]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_S_PIX_TDATA> [get_ports {s_pix_tdata[*]}]  ;# 24 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_S_PIX_TUSER> [get_ports {s_pix_tuser[*]}]  ;# 24 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_TVALID> [get_ports m_fb_tvalid]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_TREADY> [get_ports m_fb_tready]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_TDATA> [get_ports {m_fb_tdata[*]}]  ;# 24 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_TUSER> [get_ports m_fb_tuser]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_TLAST> [get_ports m_fb_tlast]
#PIN set_property PACKAGE_PIN <PLACEHOLDER_M_FB_ADDR> [get_ports {m_fb_addr[*]}]  ;# 20 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_STAT_RAYS> [get_ports {stat_rays[*]}]  ;# 20 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_STAT_OK_SEGMENTS> [get_ports {stat_ok_segments[*]}]  ;# 20 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_STAT_FAILED_TESTS> [get_ports {stat_failed_tests[*]}]  ;# 20 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_STAT_CYCLES> [get_ports {stat_cycles[*]}]  ;# 40 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_STAT_ERRORS> [get_ports {stat_errors[*]}]  ;# 20 bits: one pin per bit
#PIN set_property PACKAGE_PIN <PLACEHOLDER_ERROR> [get_ports error]
#PIN set_property IOSTANDARD LVCMOS18 [get_ports *]

# ---- stand-alone builds only: I/O delays relative to clk (placeholders, 2 ns each way) ------
#PIN set_input_delay  -clock clk 2.000 [get_ports -filter {DIRECTION == IN && NAME != clk}]
#PIN set_output_delay -clock clk 2.000 [get_ports -filter {DIRECTION == OUT}]
