# make chapter3 [SCALE=ci|demo|thesis] [RUN=...] [-j N]: thesis chapter 3
# (each step of the study a file target), written under out/chapter3/<scale>/:
#
#   sample_e<e>.h5                 gen-sample densified to void ratio e (3.1.1)
#   triaxial_e<e>.h5               drained triaxial to 20 % (3.1.2, Fig. 3.2-3.3)
#   states/e<e>_strain<s>.h5       states at eps_zz = s, every s of CH3_STRAINS
#   chains/e<e>_strain<s>.h5       force chains (3.2.1, Fig. 3.5-3.7)
#   chains/series_e<e>.h5          chains over all states of a sample: lifespans (Fig. 3.8)
#   autocorr/e<e>_strain<s>_<phase>.h5   two-point autocorrelation, 2D porosity (3.2.2, Fig. 3.9-3.11)
#   porenet/e<e>_strain<n>.h5      pores and constrictions at n of CH3_NETWORK_STRAINS (3.3.1-3.3.2, Fig. 3.13-3.14)
#   transport/e<e>_strain<n>.h5    travel distances, linear pressure (3.3.3, Fig. 3.17's and 3.22's comparison)
#   seep/oneway_e<e>_strain<n>.h5  PFV one-way pressure field of every network state, first gradient
#   transport/pfv_e<e>_strain<n>.h5  travel distances in it (3.3.3, Fig. 3.16-3.17), with 60
#                                  drawn paths (.xmf: polylines)
#   seep/oneway_I<I>.h5            PFV pressure field of the dense sample (3.4, Fig. 3.23)
#   transport/pfv_I<I>.h5          transport in the PFV pressure field (Fig. 3.22)
#   seep/coupled_I<I>.h5           DEM-PFV run: measured transport (Fig. 3.19-3.21)
#   sensitivity/<flag>_<v>.h5      chains with one threshold changed (Fig. 3.4)
#   chains/coupled_I<I>.h5         chains of the coupled run's end state (Z_c, Fig. 3.19)
#   pictures/fig3_<n>.png          ParaView pictures (Fig. 3.1, 3.5, 3.13, 3.16, 3.19)
#   report.html, ledger.json    the report and its reproduction ledger
#

include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

CH3_SAMPLE_P := CH3_COUNT CH3_RADIUS_RATIO CH3_MEAN_RADIUS CH3_SEED CH3_SAMPLE_STRESS CH3_SAMPLE_FUNB
CH3_TRIAX_P := CH3_CONFINING CH3_STRAIN_RATE CH3_AXIAL_STRAIN CH3_TRIAX_FUNB CH3_STRAINS
# every (void ratio, strain) state: chains and autocorrelation, the curves
# against strain (Fig. 3.6, 3.8, 3.11); the pore networks and transport at
# the few strains of CH3_NETWORK_STRAINS (Fig. 3.14, 3.17: four in the thesis)
CH3_KEYS := $(foreach e,$(CH3_VOID_RATIOS),$(foreach s,$(CH3_STRAINS),e$(e)_strain$(s)))
CH3_NET_KEYS := $(foreach e,$(CH3_VOID_RATIOS),$(foreach s,$(CH3_NETWORK_STRAINS),e$(e)_strain$(s)))
$(if $(filter-out $(CH3_STRAINS),$(CH3_NETWORK_STRAINS)),$(error CH3_NETWORK_STRAINS must be among CH3_STRAINS: $(filter-out $(CH3_STRAINS),$(CH3_NETWORK_STRAINS))))
$(if $(filter-out $(firstword $(CH3_STRAINS)),$(firstword $(CH3_NETWORK_STRAINS))),$(error CH3_NETWORK_STRAINS must start with the first of CH3_STRAINS (the isotropic state)))
CH3_DENSE := $(lastword $(CH3_VOID_RATIOS))
CH3_FLOW_STATE := $(CH3_DIR)/states/e$(CH3_DENSE)_strain$(firstword $(CH3_STRAINS)).h5
CH3_FLOW_THETA := $(if $(filter x,$(CH3_FLOW_DIRECTION)),0,$(if $(filter z,$(CH3_FLOW_DIRECTION)),90,$(error CH3_FLOW_DIRECTION must be x or z (the (x, z) plane of transport))))

# The void ratio is part of the file name; the parameter stamps cover the rest.
define ch3_sample
$(CH3_DIR)/sample_e$(1).h5: $(call params,$(CH3_DIR),$(CH3_SAMPLE_P)) $(call uses,gen-sample)
	@mkdir -p $$(@D)
	$(call tool,gen-sample) --count $(CH3_COUNT) --radius-ratio $(CH3_RADIUS_RATIO) --mean-radius $(CH3_MEAN_RADIUS) \
	  --void-ratio $(1) --stress $(CH3_SAMPLE_STRESS) --funb $(CH3_SAMPLE_FUNB) --seed $(CH3_SEED) $(DYN_FLAGS) -o $$@
$(CH3_DIR)/triaxial_e$(1).h5 $(foreach s,$(CH3_STRAINS),$(CH3_DIR)/states/e$(1)_strain$(s).h5) &: $(CH3_DIR)/sample_e$(1).h5 $(call params,$(CH3_DIR),$(CH3_TRIAX_P)) $(call uses,triaxial)
	@mkdir -p $(CH3_DIR)/states
	$(call tool,triaxial) $$< --confining $(CH3_CONFINING) --strain-rate $(CH3_STRAIN_RATE) --axial-strain $(CH3_AXIAL_STRAIN) \
	  --funb $(CH3_TRIAX_FUNB) --save-strain $(call csv,$(CH3_STRAINS)) --save-prefix $(CH3_DIR)/states/e$(1) $(DYN_FLAGS) -o $(CH3_DIR)/triaxial_e$(1).h5
endef
$(foreach e,$(CH3_VOID_RATIOS),$(eval $(call ch3_sample,$(e))))

CH3_RESULTS := $(foreach e,$(CH3_VOID_RATIOS),$(CH3_DIR)/triaxial_e$(e).h5)

$(CH3_DIR)/chains/%.h5: $(CH3_DIR)/states/%.h5 $(call uses,chains)
	@mkdir -p $(@D)
	$(call tool,chains) $< -o $@
CH3_RESULTS += $(foreach k,$(CH3_KEYS),$(CH3_DIR)/chains/$(k).h5)

# Fig. 3.8: one chains run over all the states of a sample, in strain order
# (particles matched by id): how long each particle chained at eps_zz = 0
# stays chained. The lifespan resolution is the spacing of CH3_STRAINS.
define ch3_series
$(CH3_DIR)/chains/series_e$(1).h5: $(foreach s,$(CH3_STRAINS),$(CH3_DIR)/states/e$(1)_strain$(s).h5) $(call uses,chains)
	@mkdir -p $$(@D)
	$(call tool,chains) $$^ -o $$@
endef
$(foreach e,$(CH3_VOID_RATIOS),$(eval $(call ch3_series,$(e))))
CH3_RESULTS += $(foreach e,$(CH3_VOID_RATIOS),$(CH3_DIR)/chains/series_e$(e).h5)

# Fig. 3.4: one chains run per threshold value (sensitivity/<flag>_<value>.h5);
# the value is in the name, so a changed list adds or drops targets only.
define ch3_sensitivity
$(CH3_DIR)/sensitivity/$(1)_%.h5: $(CH3_FLOW_STATE) $(call uses,chains)
	@mkdir -p $$(@D)
	$(call tool,chains) $$< --$(1) $$* -o $$@
endef
$(foreach f,stress-ratio theta-max min-length,$(eval $(call ch3_sensitivity,$(f))))
CH3_RESULTS += $(foreach v,$(CH3_SENS_STRESS_RATIOS),$(CH3_DIR)/sensitivity/stress-ratio_$(v).h5) \
  $(foreach v,$(CH3_SENS_THETA_MAX),$(CH3_DIR)/sensitivity/theta-max_$(v).h5) \
  $(foreach v,$(CH3_SENS_MIN_LENGTH),$(CH3_DIR)/sensitivity/min-length_$(v).h5)
define ch3_autocorr
$(CH3_DIR)/autocorr/%_$(1).h5: $(CH3_DIR)/chains/%.h5 $(call params,$(CH3_DIR),CH3_AUTOCORR_WIDTH) $(call uses,autocorr)
	@mkdir -p $$(@D)
	$(call tool,autocorr) $$< --phase $(1) $(if $(CH3_AUTOCORR_WIDTH),--width $(CH3_AUTOCORR_WIDTH)) -o $$@
endef
$(foreach p,$(CH3_PHASES),$(eval $(call ch3_autocorr,$(p))))
CH3_RESULTS += $(foreach k,$(CH3_KEYS),$(foreach p,$(CH3_PHASES),$(CH3_DIR)/autocorr/$(k)_$(p).h5))

# with chains: also the pdfs of chained and non-chained grains (Fig. 3.14)
$(CH3_DIR)/porenet/%.h5: $(CH3_DIR)/states/%.h5 $(CH3_DIR)/chains/%.h5 $(call uses,porenet)
	@mkdir -p $(@D)
	$(call tool,porenet) $< --chains $(word 2,$^) -o $@
CH3_RESULTS += $(foreach k,$(CH3_NET_KEYS),$(CH3_DIR)/porenet/$(k).h5)
CH3_TRANSPORT_ARGS = $(if $(CH3_TRANSPORT_RADII),--radii $(call csv,$(CH3_TRANSPORT_RADII)))
$(CH3_DIR)/transport/e%.h5: $(CH3_DIR)/porenet/e%.h5 $(call params,$(CH3_DIR),CH3_TRANSPORT_RADII CH3_FLOW_DIRECTION) $(call uses,transport)
	@mkdir -p $(@D)
	$(call tool,transport) $< --theta $(CH3_FLOW_THETA) $(CH3_TRANSPORT_ARGS) -o $@
CH3_RESULTS += $(foreach k,$(CH3_NET_KEYS),$(CH3_DIR)/transport/$(k).h5)

# Flow along CH3_FLOW_DIRECTION through the densest sample at eps_zz = 0
# (the isotropic state at sigma_0): pressure field alone, and coupled run.
$(CH3_DIR)/seep/oneway_I%.h5: $(CH3_FLOW_STATE) $(call params,$(CH3_DIR),CH3_FLOW_DIRECTION FLOW_WALLS) $(call uses,seep)
	@mkdir -p $(@D)
	$(call tool,seep) $< --gradient $* --direction $(CH3_FLOW_DIRECTION) $(FLOW_WALLS) --mode one-way -o $@
$(CH3_DIR)/seep/coupled_I%.h5: $(CH3_FLOW_STATE) $(call params,$(CH3_DIR),CH3_FLOW_DIRECTION CH3_FLOW_DURATION FLOW_WALLS) $(call uses,seep)
	@mkdir -p $(@D)
	$(call tool,seep) $< --gradient $* --direction $(CH3_FLOW_DIRECTION) $(FLOW_WALLS) --mode coupled --duration $(CH3_FLOW_DURATION) $(DYN_FLAGS) -o $@
CH3_RESULTS += $(foreach i,$(CH3_FLOW_GRADIENTS),$(CH3_DIR)/seep/oneway_I$(i).h5 $(CH3_DIR)/seep/coupled_I$(i).h5)
$(CH3_DIR)/transport/pfv_I%.h5: $(CH3_DIR)/porenet/e$(CH3_DENSE)_strain$(firstword $(CH3_STRAINS)).h5 $(CH3_DIR)/seep/oneway_I%.h5 $(call params,$(CH3_DIR),CH3_TRANSPORT_RADII) $(call uses,transport)
	@mkdir -p $(@D)
	$(call tool,transport) $< --pressure $(word 2,$^) $(CH3_TRANSPORT_ARGS) -o $@
CH3_RESULTS += $(foreach i,$(CH3_FLOW_GRADIENTS),$(CH3_DIR)/transport/pfv_I$(i).h5)

# Fig. 3.16-3.17: transport on the PFV one-way pressure map of every network
# state (CH3_NET_KEYS), as the thesis, at the first gradient CH3_FLOW_I (the
# paths do not depend on I: the one-way pressure field scales with it). The
# dense isotropic state's field is seep/oneway_I<CH3_FLOW_I>.h5 already, so
# it is not computed twice.
CH3_FIRST := e$(CH3_DENSE)_strain$(firstword $(CH3_STRAINS))
CH3_FLOW_I := $(firstword $(CH3_FLOW_GRADIENTS))
$(CH3_DIR)/seep/oneway_e%.h5: $(CH3_DIR)/states/e%.h5 $(call params,$(CH3_DIR),CH3_FLOW_DIRECTION CH3_FLOW_I FLOW_WALLS) $(call uses,seep)
	@mkdir -p $(@D)
	$(call tool,seep) $< --gradient $(CH3_FLOW_I) --direction $(CH3_FLOW_DIRECTION) $(FLOW_WALLS) --mode one-way -o $@
ch3_oneway = $(if $(filter $(1),$(CH3_FIRST)),$(CH3_DIR)/seep/oneway_I$(CH3_FLOW_I).h5,$(CH3_DIR)/seep/oneway_$(1).h5)
define ch3_pfv
$(CH3_DIR)/transport/pfv_$(1).h5: $(CH3_DIR)/porenet/$(1).h5 $(call ch3_oneway,$(1)) $(call params,$(CH3_DIR),CH3_TRANSPORT_RADII) $(call uses,transport)
	@mkdir -p $$(@D)
	$(call tool,transport) $$< --pressure $$(word 2,$$^) $(CH3_TRANSPORT_ARGS) -o $$@
endef
$(foreach k,$(CH3_NET_KEYS),$(eval $(call ch3_pfv,$(k))))
CH3_RESULTS += $(foreach k,$(CH3_NET_KEYS),$(CH3_DIR)/transport/pfv_$(k).h5)

# The ParaView pictures (pipelines/common.mk, render): the dense sample
# (Fig. 3.1), its force chains as tubes and its constrictions at the first and
# last strain (Fig. 3.5, 3.13), its particles by Z_c before and after the
# coupled flow at the first gradient (Fig. 3.19; chains of the flow's end
# state give Z_c).
CH3_LAST := e$(CH3_DENSE)_strain$(lastword $(CH3_NETWORK_STRAINS))
$(CH3_DIR)/chains/coupled_I%.h5: $(CH3_DIR)/seep/coupled_I%.h5 $(call uses,chains)
	@mkdir -p $(@D)
	$(call tool,chains) $< -o $@
$(CH3_DIR)/pictures/fig3_1.png: $(CH3_DIR)/sample_e$(CH3_DENSE).h5 $(RENDER_PY)
	$(call render,radius,$(<:.h5=.xmf)='e = $(CH3_DENSE)')
$(CH3_DIR)/pictures/fig3_5.png: $(CH3_DIR)/chains/$(CH3_FIRST).h5 $(CH3_DIR)/chains/$(CH3_LAST).h5 $(RENDER_PY)
	$(call render,chains,$(CH3_DIR)/chains/$(CH3_FIRST).xmf='(a) eps_zz = 0' $(CH3_DIR)/chains/$(CH3_LAST).xmf='(b) eps_zz = $(lastword $(CH3_NETWORK_STRAINS))')
$(CH3_DIR)/pictures/fig3_13.png: $(CH3_DIR)/porenet/$(CH3_FIRST).h5 $(CH3_DIR)/porenet/$(CH3_LAST).h5 $(RENDER_PY)
	$(call render,constrictions,$(CH3_DIR)/porenet/$(CH3_FIRST).xmf='(a)' $(CH3_DIR)/porenet/$(CH3_LAST).xmf='(b)')
$(CH3_DIR)/pictures/fig3_19.png: $(CH3_DIR)/chains/$(CH3_FIRST).h5 $(CH3_DIR)/chains/coupled_I$(CH3_FLOW_I).h5 $(RENDER_PY)
	$(call render,coordination,$(CH3_DIR)/chains/$(CH3_FIRST).xmf='(a) before' $(CH3_DIR)/chains/coupled_I$(CH3_FLOW_I).xmf='(b) after I = $(CH3_FLOW_I)')
CH3_RESULTS += $(call pictures,$(foreach f,3_1 3_5 3_13 3_19,$(CH3_DIR)/pictures/fig$(f).png))
# Fig. 3.16: the 60 drawn paths (r = 0) of the dense isotropic state in its PFV
# pressure field, over its transparent particles.
$(CH3_DIR)/pictures/fig3_16.png: $(CH3_DIR)/transport/pfv_$(CH3_FIRST).h5 $(CH3_DIR)/states/$(CH3_FIRST).h5 $(RENDER_PY)
	$(call render,paths,$(<:.h5=.xmf)='e = $(CH3_DENSE)$(comma) eps_zz = 0$(comma) r = 0' --particles $(CH3_DIR)/states/$(CH3_FIRST).xmf)
CH3_RESULTS += $(call pictures,$(CH3_DIR)/pictures/fig3_16.png)

$(CH3_DIR)/report.html: $(CH3_RESULTS) $(REPORT_PY) | deps
	$(call report,3,$(CH3_DIR))

.PHONY: chapter3 chapter3-clean
chapter3: $(CH3_DIR)/report.html
	@echo "chapter3: open $(CH3_DIR)/report.html"

chapter3-clean:
	rm -rf $(CH3_DIR)
