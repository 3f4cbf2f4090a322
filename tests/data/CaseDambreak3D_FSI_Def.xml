<?xml version="1.0" encoding="UTF-8" ?>
<!-- CaseDambreak3D_FSI_Def.xml: DualSPHysics' own definition of this FlexStruc example, copied verbatim (github.com/DualSPHysics/DualSPHysics, examples/flexstruc/, commit cedbb95, DualSPHysics 5.2/5.4 FlexStruc; LGPL-2.1; the project's reference set dsph-flexstruc-examples/). tests/tools/test_dsph_import.py imports it; cases/dambreak3d_fsi.json is its import. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" comment="Gravitational acceleration" units_comment="m/s^2" />
            <rhop0 value="997" comment="Reference density of the fluid" units_comment="kg/m^3" />
            <hswl value="0" auto="true" comment="Maximum still water level to calculate speedofsound using coefsound" units_comment="metres (m)" />
            <gamma value="7" comment="Polytropic constant for water used in the state equation" />
            <speedsystem value="10" auto="false" comment="Maximum system speed (by default the dam-break propagation is used)" />
            <coefsound value="10" comment="Coefficient to multiply speedsystem" />
            <speedsound value="0" auto="true" comment="Speed of sound to use in the simulation (by default speedofsound=coefsound*speedsystem)" />
            <coefh value="1.0" comment="Coefficient to calculate the smoothing length (h=coefh*sqrt(3*dp^2) in 3D)" />		
            <cflnumber value="0.1" comment="Coefficient to multiply dt" />
        </constantsdef>	
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="0.002" units_comment="metres (m)">
                <pointmin x="-0.009" y="-0.009" z="-0.017" />
                <pointmax x="0.809" y="0.109" z="0.601" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.0" y="0.0" z="0.0" />
                        <size x="0.2" y="0.1" z="0.4" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.2" y="0.0" z="0.0" />
                        <size x="0.008" y="0.1" z="0.5" />
                    </drawbox>
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.008" y="-0.008" z="-0.016" />
                        <size x="0.816" y="0.116" z="0.016" />
                    </drawbox>
                    <setmkbound mk="2" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.596" y="0.0" z="-0.008" />
                        <size x="0.008" y="0.1" z="0.098" />
                    </drawbox>
					<setmkbound mk="3" />
					<drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.008" y="-0.008" z="-0.016" />
                        <size x="0.008" y="0.116" z="0.616" />
                    </drawbox>
					<drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.8" y="-0.008" z="-0.016" />
                        <size x="0.008" y="0.116" z="0.616" />
                    </drawbox>
					<drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.008" y="-0.008" z="-0.016" />
                        <size x="0.816" y="0.008" z="0.616" />
                    </drawbox>
					<drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.008" y="0.1" z="-0.016" />
                        <size x="0.816" y="0.008" z="0.616" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="0">
                <begin mov="1" start="0.0" finish="0.12" />
                <mvfile id="1" duration="0.12">
                    <file name="DambreakGateTimeSeries.csv" fields="2" fieldtime="0" fieldz="1" />
                </mvfile>
            </objreal>
            <objreal ref="2">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <savedt/>
            <flexstrucs>
                <flexstrucbody mkbound="2" mkclamp="1">
                    <density value="1161.54" comment="Mass density" units_comment="kg/m^3" />
                    <youngmod value="8.75e5" comment="Young's Modulus" units_comment="Pa" />
                    <poissratio value="0.49" comment="Poisson ratio" />
                    <constitmodel value="3" comment="Constitutive model 1:Plane Strain (2D), 2:Plane Stress (2D), 3:St. Venant Kirchhoff (3D)" />
                    <hgfactor value="0.1" comment="Hourglass correction factor: keep as low as possible (default=0)" />
                </flexstrucbody>
            </flexstrucs>
		</special>
        <parameters>
            <parameter key="SavePosDouble" value="1" comment="Saves particle position using double precision (default=0)" />
            <parameter key="StepAlgorithm" value="1" comment="Step Algorithm 1:Verlet, 2:Symplectic (default=1)" />
            <parameter key="Kernel" value="2" comment="Interaction Kernel 1:Cubic Spline, 2:Wendland (default=2)" />
            <parameter key="ViscoTreatment" value="2" comment="Viscosity formulation 1:Artificial, 2:Laminar+SPS (default=1)" />
            <parameter key="Visco" value="8.92678034e-7" comment="Viscosity value" />
            <parameter key="DensityDT" value="1" comment="Density Diffusion Term 0:None, 1:Molteni, 2:Fourtakas, 3:Fourtakas(full) (default=0)" />
            <parameter key="DensityDTvalue" value="0.1" comment="DDT value (default=0.1)" />
            <parameter key="CoefDtMin" value="0.001" comment="Coefficient to calculate minimum time step dtmin=coefdtmin*h/speedsound (default=0.05)" />
            <parameter key="DtAllParticles" value="1" comment="Velocity of particles used to calculate DT. 1:All, 0:Only fluid/floating (default=0)" />
            <parameter key="TimeMax" value="1.0" comment="Time of simulation" units_comment="seconds" />
            <parameter key="TimeOut" value="0.01" comment="Time out data" units_comment="seconds" />
            <simulationdomain comment="Defines domain of simulation (default=Uses minimun and maximum position of the generated particles)">
                <posmin x="default" y="default" z="default" comment="e.g.: x=0.5, y=default-1, z=default-10%" />
                <posmax x="default" y="default" z="default + 100%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
